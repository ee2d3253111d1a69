# filled in by the pipeline stage
