# server/loop
