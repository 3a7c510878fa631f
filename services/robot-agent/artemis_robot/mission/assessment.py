"""The robot at the victim's side: interview, vitals, responsiveness, and the VictimReport.

``Assessment`` is the ``ArrivalHandler`` the search-and-approach loop calls on arrival. It
publishes, in order: each Transcript as it is heard, the VitalsReading, then one self-contained
VictimReport (detection with its snapshot, transcripts, vitals, complaint, mental status, START's
"follows commands" and "walks", age, pain, location). Publishing goes through the outbox, so none
of it is lost if the link is down.
"""

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from artemis_robot.backend.base import CameraFrame, RobotBackend
from artemis_robot.interview import answers
from artemis_robot.interview.dialogue import Exchange, Interview, InterviewOutcome
from artemis_robot.interview.responsiveness import judge
from artemis_robot.interview.runner import REAL_TIME, Pacing, PoseProbe, run_interview
from artemis_robot.interview.script import CLOSING, CLOSING_SILENT, SCRIPT, Question
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_robot.speech.stt import SpeechRecognizer, SttSettings, make_recognizer
from artemis_robot.vitals.sensor import SimVitalsSensor, TruthLookup, VitalsSensor, accepted, nearest_record
from artemis_shared import complaints
from artemis_shared.limits import VITAL_LIMITS
from artemis_shared.messages import (
    AbsentReason,
    ChiefComplaint,
    InterviewStatus,
    Landmark,
    Measurement,
    MentalStatus,
    Transcript,
    VictimReport,
    VitalsReading,
)
from artemis_sim.scene import Scene

log = logging.getLogger(__name__)


class _Sighting(Protocol):
    @property
    def landmarks(self) -> list[Landmark]: ...


class _PersonDetector(Protocol):
    def detect_any(self, rgb: npt.NDArray[np.uint8], horizontal_fov_rad: float) -> _Sighting | None: ...


def pose_probe_from(detector: _PersonDetector) -> PoseProbe:
    """The landmarks of the person in a camera frame, from the agent's BlazePose detector."""

    def probe(frame: CameraFrame) -> list[Landmark] | None:
        sighting = detector.detect_any(frame.rgb, frame.horizontal_fov_rad)
        return None if sighting is None else sighting.landmarks

    return probe


@dataclass(frozen=True)
class AssessmentResult:
    report: VictimReport
    outcome: InterviewOutcome


class Assessment:
    def __init__(
        self,
        incident_id: str,
        recognizer: SpeechRecognizer,
        vitals: VitalsSensor | None,
        *,
        pose_probe: PoseProbe | None = None,
        script: tuple[Question, ...] = SCRIPT,
        max_interview_s: float = 150.0,
        pacing: Pacing = REAL_TIME,
        stopping: Callable[[], bool] = lambda: False,
    ) -> None:
        self._incident_id = incident_id
        self._stopping = stopping
        self._recognizer = recognizer
        self._vitals = vitals
        self._pose_probe = pose_probe
        self._script = script
        self._max_interview_s = max_interview_s
        self._pacing = pacing
        self.last: AssessmentResult | None = None  # of the latest arrival handled

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        envelope = _Envelope(self._incident_id, backend.robot_id, encounter.encounter_id, next_seq)
        transcripts: list[Transcript] = []

        def on_exchange(exchange: Exchange) -> None:
            transcript = _transcript(envelope, exchange)
            transcripts.append(transcript)
            publish(transcript)

        outcome = self._interview(backend, encounter, on_exchange)
        readings = self._read_vitals(envelope, encounter)
        for reading in readings:
            publish(reading)
        report = _report(envelope, encounter, outcome, transcripts, readings)
        publish(report)
        # Not held: no result, rather than the one before, which was another victim's.
        self.last = None if outcome is None else AssessmentResult(report, outcome)
        if outcome is not None:
            _close(backend, outcome, encounter)

    def _interview(
        self, backend: RobotBackend, encounter: Encounter, on_exchange: Callable[[Exchange], None]
    ) -> InterviewOutcome | None:
        interview = Interview(self._script, self._max_interview_s)
        try:
            return run_interview(
                backend,
                self._recognizer,
                interview,
                pose_probe=self._pose_probe,
                on_exchange=on_exchange,
                pacing=self._pacing,
                stopping=self._stopping,
            )
        except Exception:  # a dead speaker or microphone must not cost the victim their report
            log.exception(
                "the interview of %s failed; reporting what was heard before", encounter.encounter_id
            )
        if not interview.outcome.exchanges:
            return None  # not held: says nothing about the victim
        interview.cut_short()  # its answers, and no verdict on responsiveness from a broken microphone
        return interview.outcome

    def _read_vitals(self, envelope: "_Envelope", encounter: Encounter) -> list[VitalsReading]:
        if self._vitals is None:
            return []
        try:
            signs = self._vitals.read(encounter)
        except Exception:  # a broken sensor must not cost the victim their report
            log.exception("vitals sensor %s failed for %s", self._vitals.name, encounter.encounter_id)
            signs = {vital: Measurement(absent_reason=AbsentReason.ERROR) for vital in VITAL_LIMITS}
        if not signs:
            return []
        kept, refused = accepted(signs)
        if refused:
            log.warning(
                "vitals sensor %s gave %s for %s, which the contract refuses: sent as failed readings",
                self._vitals.name,
                {v: getattr(signs.get(v), "value", None) for v in refused},
                encounter.encounter_id,
            )
        return [VitalsReading(**envelope.fields(), sensor=self._vitals.name, **kept)]


def _close(backend: RobotBackend, outcome: InterviewOutcome, encounter: Encounter) -> None:
    """The last words, after the report is out: a speaker failing now must not end the mission."""
    try:
        backend.speak(CLOSING if outcome.spoke else CLOSING_SILENT)
    except Exception:
        log.exception("could not say the closing words to %s", encounter.encounter_id)


@dataclass(frozen=True)
class _Envelope:
    incident_id: str
    robot_id: str
    encounter_id: str
    next_seq: NextSeq

    def fields(self) -> dict[str, Any]:
        return {
            "incident_id": self.incident_id,
            "robot_id": self.robot_id,
            "seq": self.next_seq(),
            "encounter_id": self.encounter_id,
        }


def _transcript(envelope: _Envelope, exchange: Exchange) -> Transcript:
    question = exchange.prompt.question
    return Transcript(
        **envelope.fields(),
        question_id=question.question_id
        if exchange.prompt.attempt == 1
        else f"{question.question_id}.{exchange.prompt.attempt}",
        question=exchange.prompt.wording,
        recognised_text=exchange.heard.text,
        stt_engine=exchange.heard.engine,
        stt_confidence=exchange.heard.confidence,
        responded=exchange.heard.spoke,
    )


def _complaint(outcome: InterviewOutcome) -> ChiefComplaint | None:
    """The answer to "where does it hurt", else anything else the victim said that names one."""
    answer = outcome.answers.get("complaint")
    if isinstance(answer, answers.Complaint):
        return _chief(answer, outcome, "complaint")
    for exchange in outcome.exchanges:
        found = answers.complaint(exchange.heard.text)
        if found is not None and found.category != complaints.OTHER:
            return ChiefComplaint(
                text=found.text, category=found.category, confidence=exchange.heard.confidence
            )
    return None


def _chief(answer: answers.Complaint, outcome: InterviewOutcome, question_id: str) -> ChiefComplaint:
    """The complaint with the engine's confidence in the words it came from: not the newest asking's,
    which may be the silence after an unplaced complaint was asked again."""
    confidence = next(
        (
            e.heard.confidence
            for e in reversed(outcome.exchanges)
            if e.prompt.question.question_id == question_id and (e.heard.text or "").strip() == answer.text
        ),
        None,
    )
    return ChiefComplaint(text=answer.text, category=answer.category, confidence=confidence)


def _number(outcome: InterviewOutcome, question_id: str) -> float | None:
    value = outcome.answers.get(question_id)
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def _ambulatory(outcome: InterviewOutcome, mental_status: MentalStatus) -> bool | None:
    """Self-reported: "Can you walk?" answered yes or no; an unresponsive person does not walk."""
    if mental_status is MentalStatus.UNRESPONSIVE:
        return False
    walk = outcome.answers.get("walk")
    return walk if isinstance(walk, bool) else None


def _oriented(outcome: InterviewOutcome) -> bool:
    """Sensible answers to at least two of the open questions (see ``responsiveness``): a named
    complaint (words the mapper cannot place do not count), a pain score, an age."""
    complaint = outcome.answers.get("complaint")
    named = isinstance(complaint, answers.Complaint) and complaint.category != complaints.OTHER
    numbers = [_number(outcome, q) is not None for q in ("pain", "age")]
    return named + sum(numbers) >= 2


def _interview_status(outcome: InterviewOutcome) -> InterviewStatus:
    if outcome.cut_short:
        return InterviewStatus.CUT_SHORT
    return InterviewStatus.TIMED_OUT if outcome.timed_out else InterviewStatus.COMPLETED


def _interview_fields(outcome: InterviewOutcome | None) -> dict[str, Any]:
    """What the interview tells the report; only that it was not held when it could not be (a failed
    speaker or microphone says nothing about the victim, least of all that they are unresponsive).
    An interview cut short gives its answers but no verdict on responsiveness: it may have stopped
    before the questions that tell "does not answer" from "was not asked yet"."""
    if outcome is None:
        return {"interview": InterviewStatus.NOT_HELD}
    pain = _number(outcome, "pain")
    heard = {
        "interview": _interview_status(outcome),
        "complaint": _complaint(outcome),
        "age_years": _number(outcome, "age"),
        "pain_0_10": None if pain is None else round(pain),
    }
    if outcome.cut_short:
        walk = outcome.answers.get("walk")
        return {**heard, "ambulatory": walk if isinstance(walk, bool) else None}
    status = judge(outcome.spoke, outcome.command_obeyed, _oriented(outcome))
    return {
        **heard,
        "mental_status": status.mental_status,
        "follows_commands": status.follows_commands,
        "ambulatory": _ambulatory(outcome, status.mental_status),
    }


def _report(
    envelope: _Envelope,
    encounter: Encounter,
    outcome: InterviewOutcome | None,
    transcripts: Sequence[Transcript],
    readings: Sequence[VitalsReading],
) -> VictimReport:
    return VictimReport(
        **envelope.fields(),
        location=encounter.victim_position,
        location_uncertainty_m=encounter.location_uncertainty_m,
        detection=encounter.detection,
        vitals=list(readings),
        transcripts=list(transcripts)[-50:],
        **_interview_fields(outcome),
    )


def build_assessment(
    incident_id: str,
    *,
    scene: Scene | None = None,
    detector: _PersonDetector | None = None,
    vitals: VitalsSensor | None = None,
    pacing: Pacing = REAL_TIME,
    stt: SttSettings | None = None,
    truth: TruthLookup | None = None,
    stopping: Callable[[], bool] = lambda: False,
) -> Assessment:
    """The handler as the agent uses it: STT from ARTEMIS_ROBOT_STT_* settings, the sim's vitals
    sensor when a scene is given (a real sensor is passed as ``vitals``), BlazePose for the command.
    The sim sensor reads the victim ``truth`` names (the world's), else the one nearest the estimate."""
    if vitals is None and scene is not None:
        vitals = SimVitalsSensor(truth or nearest_record(scene), seed=scene.seed)
    return Assessment(
        incident_id,
        make_recognizer(stt or SttSettings()),
        vitals,
        pose_probe=None if detector is None else pose_probe_from(detector),
        pacing=pacing,
        stopping=stopping,
    )
