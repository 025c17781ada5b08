"""Scene description: cameras, lights, materials, and the flattened RenderScene."""
