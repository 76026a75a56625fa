// optimize: see the headers in this folder.
