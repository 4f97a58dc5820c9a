// morphology_parse: being written.
