# server/app
