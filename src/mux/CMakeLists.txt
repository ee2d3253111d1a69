# filled in by the mux stage
