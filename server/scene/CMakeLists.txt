# server/scene
