# server: see README.md in this folder.
