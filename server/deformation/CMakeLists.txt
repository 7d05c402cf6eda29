# server/deformation
