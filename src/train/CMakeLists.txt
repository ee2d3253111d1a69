# filled in by the train stage
