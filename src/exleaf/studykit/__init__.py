"""studykit."""
