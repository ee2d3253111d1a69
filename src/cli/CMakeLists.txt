# filled in by the cli stage
