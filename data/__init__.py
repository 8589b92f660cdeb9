"""Package data: the body catalogue and bundled default surrogates."""
