"""ARTEMIS triage-api: vitals, age and complaint in; acuity out. Stateless."""
