"""The craft and its equations of motion: case parameters, tip shapes, Eq 14 scaling, the
equations of motion from the Lagrangian (Eqs 2-11) and their integration (scipy and the batched
compiled fast path)."""
