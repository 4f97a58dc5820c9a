# tests/worker: filled in by its owner.
