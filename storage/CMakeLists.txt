# storage: see README.md in this folder.
