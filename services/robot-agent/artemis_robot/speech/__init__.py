"""Speech at the victim's side: audio helpers, espeak-ng synthesis, and offline recognition."""
