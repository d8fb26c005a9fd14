"""JSON Schemas of the inputs that are not case files (design specs)."""
