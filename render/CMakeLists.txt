# the face renderer
