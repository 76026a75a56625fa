// studies: study runners and reports.
