// dem: see the headers in this folder.
