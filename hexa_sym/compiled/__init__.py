"""The compiled evaluator: C generation, compilation, the library cache and the evaluators."""
