# ercs_db: the SQLite ledger, and the ercs-query binary.
