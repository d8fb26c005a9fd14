"""What a reader sees: figures, Rerun recordings and the report."""
