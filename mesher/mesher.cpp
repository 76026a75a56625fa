// mesher: see the headers in this folder.
