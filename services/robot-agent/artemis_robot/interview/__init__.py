"""The spoken interview beside a victim: questions, answer parsing, the dialogue, responsiveness."""
