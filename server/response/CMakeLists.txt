# server/response
