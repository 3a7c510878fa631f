"""Triage assessments: the /v1/triage endpoints."""
