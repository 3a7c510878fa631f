"""Training and evaluation of the triage model (``python -m artemis_triage.training``).

Heavy dependencies (torch, scikit-learn, pandas) live here, never in the serving path:
triage-api needs only ``artemis_triage.features`` and the files in ``models/``.
"""
