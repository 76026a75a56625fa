// design: see the headers in this folder.
