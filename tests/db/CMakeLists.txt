# tests/db: filled in by its owner.
