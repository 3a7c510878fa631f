"""What ``GET /v1/model`` says about the served model."""

from typing import Any

from pydantic import BaseModel

from artemis_shared.triage import ModelRef


class ModelInfo(BaseModel):
    model: ModelRef
    classes: list[int]
    features: list[str]  # the input vector, in order
    metrics: dict[str, Any]  # the headline figures training measured on held-out data
    rules: list[str]  # every safety rule that can fire on top of the model
