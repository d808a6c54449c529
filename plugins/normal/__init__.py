"""Normal-slot contact sub-models (the first slot the engine evaluates)."""
