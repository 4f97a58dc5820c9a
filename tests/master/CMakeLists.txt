# tests/master: filled in by its owner.
