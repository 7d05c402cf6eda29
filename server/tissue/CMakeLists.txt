# server/tissue
