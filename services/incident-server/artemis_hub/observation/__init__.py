"""What robots observed of a person: detections, vitals, interview transcripts, reports."""
