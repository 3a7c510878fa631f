from collections import Counter
from artemis_triage import features

def install(nh_min: int, kt_min: int, mode: str) -> None:
    def vocabulary(rows, min_rows=features.MIN_TOKEN_ROWS):
        counts = {True: Counter(), False: Counter()}
        for row in rows:
            has_avpu = features._text(row.get("mental_status")) is not None
            counts[has_avpu].update(features.complaint_tokens(features._text(row.get("chief_complaint"))))
        nh = {t for t, n in counts[False].items() if n >= nh_min}
        kt = {t for t, n in counts[True].items() if n >= kt_min}
        return sorted(nh & kt if mode == "both" else nh | kt)
    features.vocabulary = vocabulary
