# filled in by the audio stage
