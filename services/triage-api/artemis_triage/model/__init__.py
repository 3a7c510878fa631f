"""The served model: loading, verification, inference."""
