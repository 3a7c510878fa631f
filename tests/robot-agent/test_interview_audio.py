"""The interview end to end on audio: espeak-ng replies generated here, the real Whisper recogniser,
the real voice gate, the real Assessment handler publishing Transcripts, vitals and the report."""

from typing import Any

from artemis_robot.interview.runner import Pacing
from artemis_robot.interview.script import HEAR_ME, RAISE_ARM, SCRIPT
from artemis_robot.mission.assessment import Assessment
from artemis_robot.mission.encounter import Encounter
from artemis_robot.vitals.noise import NoiseModel
from artemis_robot.vitals.sensor import SimVitalsSensor
from artemis_shared.messages import (
    InterviewStatus,
    MentalStatus,
    PersonDetection,
    Pose2D,
    RobotMessage,
    SitePoint,
    Transcript,
    VictimReport,
    VitalsReading,
)
from artemis_sim.scene import PatientRecord, SceneVictim
from artemis_sim.voice import VictimVoice

RECORD = PatientRecord(
    source="test", acuity=2, age_years=67, heart_rate_bpm=128, resp_rate_per_min=28, spo2_pct=91,
    complaint="My leg is broken",
)  # fmt: skip


class Sink:
    def __init__(self) -> None:
        self.messages: list[RobotMessage] = []
        self._seq = 0
        self.encounter: Encounter | None = None

    def publish(self, message: RobotMessage) -> None:
        self.messages.append(message)

    def next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def of(self, kind: type[RobotMessage]) -> list[Any]:
        return [m for m in self.messages if isinstance(m, kind)]


def encounter() -> Encounter:
    pose = Pose2D(x_m=3.0, y_m=1.0, yaw_rad=0.0)
    detection = PersonDetection(
        incident_id="inc", robot_id="r1", seq=0, encounter_id="r1-e1", detector="scripted", bearing_rad=0.0,
        robot_pose=pose, confidence=0.9,
    )  # fmt: skip
    return Encounter("r1-e1", detection, pose, SitePoint(x_m=4.0, y_m=1.0), 0.4)


def victim(responsive: bool, walks: bool = False) -> SceneVictim:
    return SceneVictim(
        victim_id="v1", x_m=4, y_m=1, posture="lying", walks=walks, responsive=responsive, record=RECORD
    )


def assess(
    backend: Any,
    whisper: Any,
    pacing: Pacing,
    script: tuple[Any, ...] = SCRIPT,
    stop_after: int | None = None,  # the robot is told to stop after this many exchanges
    max_interview_s: float = 150.0,
) -> Sink:
    sink = Sink()
    sink.encounter = encounter()
    vitals = SimVitalsSensor(lambda _e: RECORD, NoiseModel(vital_failure_p=0.0, sensor_failure_p=0.0))

    def stopping() -> bool:
        return stop_after is not None and len(sink.of(Transcript)) >= stop_after

    handler = Assessment(
        "inc", whisper, vitals, pose_probe=backend.pose_probe, script=script,
        max_interview_s=max_interview_s, pacing=pacing, stopping=stopping,
    )  # fmt: skip
    handler.handle(backend, sink.encounter, sink.publish, sink.next_seq)
    return sink


def test_a_talking_victim_is_interviewed_and_reported(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=True)).reply)
    sink = assess(backend, whisper, pacing)
    (report,) = sink.of(VictimReport)
    assert report.complaint is not None and report.complaint.category == "limb_injury"
    assert report.age_years == 67
    assert report.pain_0_10 == 8  # the simulator's pain for acuity 2
    assert report.mental_status is MentalStatus.ALERT and report.follows_commands is True
    assert report.ambulatory is False and report.interview is InterviewStatus.COMPLETED
    assert (
        report.location == SitePoint(x_m=4.0, y_m=1.0)
        and sink.encounter is not None
        and report.detection == sink.encounter.detection
    )
    transcripts = sink.of(Transcript)
    asked = [q.question_id for q in SCRIPT]
    asked.insert(asked.index("age") + 1, "age_confirm")  # "You said 67 years old. Is that right?"
    assert [t.question_id for t in transcripts] == asked  # each asked once
    assert report.transcripts == transcripts and all(t.responded for t in transcripts)
    assert all(t.stt_engine.startswith("faster-whisper") for t in transcripts)
    # the complaint is heard with its question as context, the rest without (script.py says why)
    expected = [t.question if t.question_id == "complaint" else None for t in transcripts]
    assert whisper.counter.contexts == expected
    (vitals,) = sink.of(VitalsReading)
    assert report.vitals == [vitals] and vitals.heart_rate_bpm is not None
    assert sink.messages[-1] is report  # the report comes last, after every part it contains
    assert backend.said[-1].startswith("Thank you")


def test_an_unresponsive_victim_is_asked_again_then_given_a_command(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=False)).reply, noise_rms=200.0, obeys=False)
    sink = assess(backend, whisper, pacing)
    (report,) = sink.of(VictimReport)
    assert report.mental_status is MentalStatus.UNRESPONSIVE and report.follows_commands is False
    assert report.ambulatory is False and report.complaint is None and report.age_years is None
    assert report.interview is InterviewStatus.COMPLETED  # silence ends the script, by design
    asked = [t.question_id for t in sink.of(Transcript)]
    assert asked == ["hear_me", "hear_me.2", "hear_me.3", "raise_arm"]
    assert not any(t.responded for t in sink.of(Transcript))
    assert whisper.engine_calls == 0  # silence in street noise never reached Whisper


def test_a_victim_who_talks_but_does_not_obey_is_verbal(
    whisper: Any, talking_backend: Any, replies: Any, pacing: Pacing
) -> None:
    backend = talking_backend(
        replies([None, "Yes, I hear you.", "What?", "I don't understand."]), obeys=False
    )
    sink = assess(backend, whisper, pacing, script=(HEAR_ME, RAISE_ARM))
    (report,) = sink.of(VictimReport)
    asked = [(t.question_id, t.responded) for t in sink.of(Transcript)]
    assert asked == [("hear_me", False), ("hear_me.2", True), ("raise_arm", True), ("raise_arm.2", True)]
    assert report.mental_status is MentalStatus.VERBAL and report.follows_commands is False


def test_a_victim_who_answers_sensibly_is_alert_even_when_the_arm_is_not_seen(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=True)).reply, obeys=False)
    sink = assess(backend, whisper, pacing)
    (report,) = sink.of(VictimReport)
    assert report.complaint is not None and report.age_years == 67  # oriented: complaint, pain, age
    assert report.mental_status is MentalStatus.ALERT and report.follows_commands is False


def test_a_dead_speaker_still_reports_the_victim_with_vitals_and_an_unknown_mental_status(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=True)).reply)

    def broken(_text: str) -> float:
        raise TimeoutError("the speaker does not answer")

    backend.speak = broken
    sink = assess(backend, whisper, pacing)
    (report,) = sink.of(VictimReport)
    assert report.location == SitePoint(x_m=4.0, y_m=1.0) and report.vitals == sink.of(VitalsReading)
    assert report.mental_status is None and report.ambulatory is None  # not "unresponsive": unknown
    assert report.interview is InterviewStatus.NOT_HELD


def test_a_robot_stopped_mid_interview_reports_what_it_heard_and_no_responsiveness_verdict(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=True)).reply)
    sink = assess(backend, whisper, pacing, stop_after=2)  # asked "can you hear me", then the complaint
    (report,) = sink.of(VictimReport)
    assert [t.question_id for t in sink.of(Transcript)] == [q.question_id for q in SCRIPT[:2]]
    assert report.complaint is not None and report.complaint.category == "limb_injury"
    assert report.age_years is None and report.pain_0_10 is None  # never asked
    assert report.mental_status is None and report.follows_commands is None  # unknown, not judged
    assert report.ambulatory is None and report.interview is InterviewStatus.CUT_SHORT
    assert report.vitals == sink.of(VitalsReading) and len(report.vitals) == 1  # still read
    assert backend.said[-1].startswith("Thank you")


def test_an_interview_past_its_time_budget_says_so_in_the_report(
    whisper: Any, talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(VictimVoice(victim(responsive=True)).reply)
    sink = assess(backend, whisper, pacing, max_interview_s=1.0)  # over after the first exchange
    (report,) = sink.of(VictimReport)
    assert [t.question_id for t in sink.of(Transcript)] == ["hear_me"]
    assert report.interview is InterviewStatus.TIMED_OUT
    assert report.age_years is None and report.pain_0_10 is None  # never asked


def test_build_assessment_wires_the_scene_sensor_and_the_configured_engine(
    talking_backend: Any, pacing: Pacing
) -> None:
    from artemis_robot.mission.assessment import build_assessment
    from artemis_robot.speech.stt import SttSettings
    from artemis_sim.scene import Scene

    scene = Scene(name="s", seed=0, width_m=8, height_m=4, rubble=[], victims=[victim(responsive=False)])
    online_but_unused = SttSettings(engine="google", allow_online=True)
    handler = build_assessment("inc", scene=scene, stt=online_but_unused, pacing=pacing)
    sink = Sink()
    handler.handle(talking_backend(lambda _q: None, obeys=False), encounter(), sink.publish, sink.next_seq)
    (vitals,) = sink.of(VitalsReading)
    assert vitals.sensor == "sim-noisy-record" and vitals.heart_rate_bpm is not None
    assert {t.stt_engine for t in sink.of(Transcript)} == {"google"}  # silence: never sent anywhere


class BrokenSensor:
    name = "broken-sensor"

    def read(self, _encounter: Encounter) -> Any:
        raise OSError("sensor cable cut")


class Heard:
    """A recogniser that hears these words in turn, so no Whisper is needed."""

    name = "heard"

    def __init__(self, texts: list[str]) -> None:
        self._texts = texts

    def recognise(self, _clip: Any, context: str | None = None) -> Any:
        from artemis_robot.speech.recognition import Recognition

        return Recognition(self._texts.pop(0) if self._texts else None, 0.9, self.name)


def test_a_microphone_that_dies_mid_interview_keeps_what_was_heard(
    talking_backend: Any, pacing: Pacing
) -> None:
    backend = talking_backend(lambda _q: None)
    listened = backend.listen

    def listen(seconds: float) -> Any:
        if len(backend.said) > 3:
            raise OSError("arecord: audio device lost")
        return listened(seconds)

    backend.listen = listen
    handler = Assessment(
        "inc", Heard(["Yes.", "My leg is broken.", "Eight out of ten."]), None, pacing=pacing
    )
    sink = Sink()
    handler.handle(backend, encounter(), sink.publish, sink.next_seq)
    (report,) = sink.of(VictimReport)
    assert report.interview is InterviewStatus.CUT_SHORT and len(report.transcripts) == 3
    assert report.complaint is not None and report.complaint.category == "limb_injury"
    assert report.pain_0_10 == 8
    assert report.mental_status is None  # a broken microphone tells nothing of responsiveness


def test_a_speaker_that_fails_on_the_last_words_does_not_end_the_mission(
    talking_backend: Any, pacing: Pacing
) -> None:
    from artemis_robot.interview.script import CLOSING, CLOSING_SILENT

    backend = talking_backend(lambda _q: None)
    spoke = backend.speak

    def speak(text: str) -> float:
        if text in (CLOSING, CLOSING_SILENT):
            raise OSError("espeak-ng: no audio device")
        return float(spoke(text))

    backend.speak = speak
    handler = Assessment("inc", Heard([]), None, pacing=pacing)
    sink = Sink()
    handler.handle(backend, encounter(), sink.publish, sink.next_seq)  # must not raise
    assert len(sink.of(VictimReport)) == 1 and handler.last is not None


class ImpossibleSensor:
    """A sensor's bad day: an oximeter reading over 100%, and a cuff's diastolic above its systolic."""

    name = "impossible-sensor"

    def read(self, _encounter: Encounter) -> Any:
        from artemis_shared.messages import Measurement

        values = {
            "heart_rate_bpm": 130.0,
            "spo2_pct": 101.0,
            "systolic_bp_mmhg": 76.0,
            "diastolic_bp_mmhg": 78.0,
        }
        return {vital: Measurement(value=value) for vital, value in values.items()}


def silent_victims_report(talking_backend: Any, pacing: Pacing, sensor: Any) -> VictimReport:
    """The report on a victim who says nothing, with vitals from ``sensor``."""
    from artemis_robot.speech.stt import SttSettings, make_recognizer

    never_used = make_recognizer(SttSettings(engine="google", allow_online=True))  # the victim is silent
    handler = Assessment("inc", never_used, sensor, pacing=pacing)
    sink = Sink()
    handler.handle(talking_backend(lambda _q: None, obeys=False), encounter(), sink.publish, sink.next_seq)
    (report,) = sink.of(VictimReport)
    assert isinstance(report, VictimReport)
    return report


def test_an_impossible_vital_costs_that_vital_not_the_report(talking_backend: Any, pacing: Pacing) -> None:
    from artemis_shared.messages import AbsentReason

    (vitals,) = silent_victims_report(talking_backend, pacing, ImpossibleSensor()).vitals
    assert vitals.heart_rate_bpm is not None and vitals.heart_rate_bpm.value == 130.0
    for refused in (vitals.spo2_pct, vitals.systolic_bp_mmhg, vitals.diastolic_bp_mmhg):
        assert refused is not None and refused.absent_reason is AbsentReason.ERROR


def test_a_broken_vitals_sensor_still_gives_a_report(talking_backend: Any, pacing: Pacing) -> None:
    from artemis_shared.messages import AbsentReason

    (vitals,) = silent_victims_report(talking_backend, pacing, BrokenSensor()).vitals
    assert vitals.sensor == "broken-sensor"
    assert vitals.heart_rate_bpm is not None and vitals.heart_rate_bpm.absent_reason is AbsentReason.ERROR
