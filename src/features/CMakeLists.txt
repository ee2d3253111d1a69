# filled in by the features stage
