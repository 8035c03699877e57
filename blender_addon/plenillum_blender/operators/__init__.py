"""The add-on's operators: bake (render the light grid, encode) and preview (relight)."""
