# server/collision
