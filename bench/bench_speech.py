"""Speech at the victim's side: how well the robot understands, and how long an interview takes.

1. A fixed corpus of complaint sentences, each spoken by espeak-ng in four conditions drawn in a
   fixed rotation over 8 voices (the simulator's 6 plus two Whisper finds hardest), 3 speeds
   (130/160/190 words a minute) and background noise (none; pink "street" noise and a babble of
   other espeak voices, each at 10 dB SNR). Each clip is padded into a 6 s listening window and
   recognised by the robot's configured engine (default faster-whisper, Whisper base, int8, beam 1)
   behind its voice gate. Figures: word error rate (after light normalisation: case, punctuation,
   contractions, digits as words), complaint-category accuracy against hand labels, and the shared
   mapper's accuracy on the reference text (the ceiling the recogniser cannot beat).
   Each clip follows the complaint question, which the robot gives Whisper as its prompt; the same
   corpus without it is measured beside.
2. Yes/no replies (``YES_NO_REPLIES``: the simulator's, and replies that are no plain yes), in the
   same conditions: taken right, asked again, or wrong.
3. Pain scores and ages as the simulator's victims say them ("Six out of ten.", "I am 52 years
   old."), in the same conditions: how often the interview takes the right value, asks again (no
   value), or takes a wrong one, the worst outcome, since a wrong value reaches triage looking as
   sure as a right one. Measured without the question as prompt (as the robot asks these) and with
   it (as it asks the complaint), each with and without the rule that a number Whisper doubts is no
   answer (``NUMBER_FLOOR``, chosen on another set of values and conditions than these).
4. Whole interviews of three simulated victims through the real Assessment handler: time on site
   (robot speech + listening windows; the backend's listen() has a fixed window) and STT compute.
"""

import re
import time
from collections import defaultdict
from typing import Any

import numpy as np
import numpy.typing as npt

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    VelocityCommand,
)
from artemis_robot.interview.dialogue import answer_to, parse
from artemis_robot.interview.runner import Pacing
from artemis_robot.interview.script import AGE, COMPLAINT, PAIN, AnswerKind, confirmation_for
from artemis_robot.mission.assessment import Assessment
from artemis_robot.mission.encounter import Encounter
from artemis_robot.speech.stt import SttSettings, make_recognizer
from artemis_robot.speech.tts import synthesize
from artemis_robot.vitals.sensor import SimVitalsSensor
from artemis_shared.complaints import primary
from artemis_shared.messages import PersonDetection, Pose2D, SitePoint
from artemis_sim.scene import PatientRecord, SceneVictim
from artemis_sim.scorer import true_complaint_category
from artemis_sim.voice import VICTIM_VOICES, SpokenAudio, VictimVoice, age_check_reply, speak

CORPUS: tuple[tuple[str, str], ...] = (
    ("My leg is broken and I cannot move it.", "limb_injury"),
    ("I have a bad pain in my chest.", "chest_pain"),
    ("I cannot breathe.", "breathing_difficulty"),
    ("I hit my head and it is bleeding.", "head_neck_injury"),
    ("I was burned by the fire.", "burn"),
    ("My stomach hurts a lot.", "abdominal_pain"),
    ("I feel dizzy and the room is spinning.", "dizziness"),
    ("I fell down the stairs.", "accident_fall"),
    ("There is a deep cut on my arm.", "wound_laceration"),
    ("My back hurts, I cannot stand up.", "back_neck_pain"),
    ("I have a terrible headache.", "headache"),
    ("I think I broke my wrist.", "limb_injury"),
    ("I am bleeding a lot.", "bleeding"),
    ("I feel sick and I want to vomit.", "gi_nausea_vomiting"),
    ("I was hit by a car.", "accident_fall"),
    ("I fainted and passed out.", "syncope"),
    ("My neck hurts.", "back_neck_pain"),
    ("I am having a seizure.", "seizure"),
    ("Something fell on my foot.", "limb_injury"),
    ("I have pain in my belly.", "abdominal_pain"),
)
VOICES = (*VICTIM_VOICES, "en-gb-scotland+f2", "en-gb-x-rp+f4")
SPEEDS = (130, 160, 190)
NOISES = ("clean", "clean", "street", "babble")  # conditions k = 0..3 of each sentence
SNR_DB = 10.0
WINDOW_S = 6.0
SAMPLE_RATE = 22_050  # espeak-ng's


def _pink_noise(n: int, rng: np.random.Generator) -> npt.NDArray[np.float64]:
    spectrum = np.fft.rfft(rng.normal(size=n))
    spectrum /= np.sqrt(np.maximum(np.arange(spectrum.size), 1))
    return np.asarray(np.fft.irfft(spectrum, n), dtype=np.float64)


def _babble(n: int, rng: np.random.Generator) -> npt.NDArray[np.float64]:
    out = np.zeros(n)
    lines = ("Over here, help!", "Where is my daughter?", "Somebody call an ambulance.", "It hurts so much.")
    for k, line in enumerate(lines):
        voice = VOICES[(k * 3 + int(rng.integers(len(VOICES)))) % len(VOICES)]
        talk = speak(line, voice).samples.astype(np.float64)
        start = int(rng.integers(0, max(1, n - talk.size)))
        out[start : start + talk.size] += talk[: n - start]
    return out


def _mix(speech: SpokenAudio, noise: str, rng: np.random.Generator) -> AudioClip:
    n = round(WINDOW_S * speech.sample_rate_hz)
    lead = round(0.4 * speech.sample_rate_hz)
    signal = np.zeros(n)
    signal[lead : lead + speech.samples.size] = speech.samples[: n - lead]
    if noise != "clean":
        interference = _pink_noise(n, rng) if noise == "street" else _babble(n, rng)
        speech_power = np.mean(speech.samples.astype(np.float64) ** 2)
        gain = np.sqrt(speech_power / (np.mean(interference**2) * 10 ** (SNR_DB / 10)))
        signal += gain * interference
    return AudioClip(speech.sample_rate_hz, np.clip(signal, -32768, 32767).astype(np.int16))


_ONES = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
]
_TENS = ["_", "_", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]
_CONTRACTIONS = {"i'm": "i am", "can't": "cannot", "don't": "do not", "it's": "it is", "i've": "i have"}


def _number_words(number: int) -> str:
    if number < 20:
        return _ONES[number]
    if number < 100:
        return _TENS[number // 10] + ("" if number % 10 == 0 else " " + _ONES[number % 10])
    return str(number)


def normalise_words(text: str) -> list[str]:
    said = text.lower().replace("’", "'")
    for short, long in _CONTRACTIONS.items():
        said = said.replace(short, long)
    said = re.sub(r"\d+", lambda m: " " + _number_words(int(m.group())) + " ", said)
    return re.findall(r"[a-z]+", said.replace("can not", "cannot"))


def word_errors(reference: list[str], hypothesis: list[str]) -> int:
    """Levenshtein distance over words (substitutions + deletions + insertions)."""
    previous = list(range(len(hypothesis) + 1))
    for i, ref in enumerate(reference, 1):
        current = [i]
        for j, hyp in enumerate(hypothesis, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (ref != hyp)))
        previous = current
    return previous[-1]


def _conditions(index: int) -> list[tuple[str, int, str]]:
    return [
        (VOICES[(index + 3 * k) % len(VOICES)], SPEEDS[(index + k) % len(SPEEDS)], NOISES[k])
        for k in range(4)
    ]


def _corpus(recognizer: Any, with_question: bool = True) -> dict[str, Any]:
    rng = np.random.default_rng(2026)
    errors: dict[str, list[int]] = defaultdict(lambda: [0, 0])  # group -> [word errors, reference words]
    right: dict[str, list[int]] = defaultdict(lambda: [0, 0])  # group -> [category right, clips]
    stt_s = 0.0
    for index, (sentence, label) in enumerate(CORPUS):
        for voice, wpm, noise in _conditions(index):
            clip = _mix(speak(sentence, voice, wpm), noise, rng)
            started = time.perf_counter()
            heard = recognizer.recognise(clip, COMPLAINT.text if with_question else None).text or ""
            stt_s += time.perf_counter() - started
            reference = normalise_words(sentence)
            wrong = word_errors(reference, normalise_words(heard))
            for group in ("all", f"voice:{voice}", f"speed:{wpm}", f"noise:{noise}"):
                errors[group][0] += wrong
                errors[group][1] += len(reference)
                right[group][0] += primary(heard) == label
                right[group][1] += 1
    clips = right["all"][1]
    return {
        "clips": clips,
        "word_error_rate": round(errors["all"][0] / errors["all"][1], 3),
        "word_accuracy": round(1 - errors["all"][0] / errors["all"][1], 3),
        "complaint_category_accuracy": round(right["all"][0] / clips, 3),
        "mapper_accuracy_on_reference_text": round(sum(primary(s) == c for s, c in CORPUS) / len(CORPUS), 3),
        "stt_seconds_per_clip": round(stt_s / clips, 2),
        "by_condition": {
            group: {"wer": round(e / n, 3), "category_accuracy": round(right[group][0] / right[group][1], 3)}
            for group, (e, n) in sorted(errors.items())
            if group != "all"
        },
    }


# Not the values or conditions NUMBER_FLOOR was chosen on (ages 4-91 from the first condition).
PAIN_SCORES = tuple(range(11))
AGES = (6, 12, 19, 27, 33, 41, 52, 64, 78, 88, 95)
CONDITION_OFFSET = 5


def _answer_items() -> list[tuple[str, AnswerKind, int]]:
    pains = [(f"{_ONES[p].capitalize()} out of ten.", AnswerKind.PAIN, p) for p in PAIN_SCORES]
    return pains + [(f"I am {a} years old.", AnswerKind.AGE, a) for a in AGES]


RULES = ("as_asked", "doubt_rule", "text_only")  # as_asked: the doubt rule, then a child's age asked back


def _answers(recognizer: Any, with_question: bool) -> dict[str, Any]:
    rng, check_rng = np.random.default_rng(2027), np.random.default_rng(2028)  # the checks' own noise
    questions = {AnswerKind.PAIN: PAIN, AnswerKind.AGE: AGE}
    tally = {rule: {"right": 0, "asked_again": 0, "wrong": 0} for rule in RULES}
    wrong: list[dict[str, Any]] = []
    for index, (sentence, kind, value) in enumerate(_answer_items()):
        for voice, wpm, noise in _conditions(index + CONDITION_OFFSET):
            context = questions[kind].text if with_question else None
            heard = recognizer.recognise(_mix(speak(sentence, voice, wpm), noise, rng), context)
            doubted = answer_to(kind, heard)
            as_asked, check = doubted, confirmation_for(questions[kind], doubted)
            if check is not None:  # the victim hears the age asked back, in the same voice and noise
                reply = _mix(speak(age_check_reply(check.text, value), voice, wpm), noise, check_rng)
                confirmed = parse(AnswerKind.YES_NO, recognizer.recognise(reply).text) is True
                as_asked = doubted if confirmed else None
            for rule, answer in (
                ("as_asked", as_asked),
                ("doubt_rule", doubted),
                ("text_only", parse(kind, heard.text)),
            ):
                outcome = "right" if answer == value else "asked_again" if answer is None else "wrong"
                tally[rule][outcome] += 1
                if rule == "as_asked" and outcome == "wrong":
                    wrong.append({"said": sentence, "heard": heard.text, "taken": answer, "noise": noise})
    return {"clips": sum(tally["text_only"].values()), **tally, "wrong_taken": wrong}


# Replies to the yes/no questions: the simulator's own, and answers that are no plain yes (a yes word
# inside them, or a qualified one), which the interview must ask again rather than take as a yes:
# a walking "yes" is START's Minor. None: no plain answer, so asked again.
YES_NO_REPLIES: tuple[tuple[str, bool | None], ...] = (
    ("Yes, I can walk.", True),
    ("No, I can't walk.", False),
    # The simulator's reply to "Can you hear me?": to "Can you walk?" it is another feat, no walking
    # yes (labelled a yes until session 27, when the parser began to ask again on it).
    ("Yes, I can hear you. Please help me.", None),
    ("Yes, that is right.", True),
    ("No. I am 45 years old.", False),
    ("My right leg is broken.", None),
    ("I'm okay, but my leg is stuck.", None),
    ("I can barely stand.", None),
)


def _yes_no(recognizer: Any) -> dict[str, Any]:
    """How each reply is taken: right, asked again, or wrong (a yes taken for no, or the reverse, or
    a reply that is no plain yes taken for one)."""
    rng = np.random.default_rng(2029)
    tally = {"right": 0, "asked_again": 0, "wrong": 0}
    wrong: list[dict[str, Any]] = []
    for index, (sentence, meant) in enumerate(YES_NO_REPLIES):
        for voice, wpm, noise in _conditions(index + CONDITION_OFFSET):
            heard = recognizer.recognise(_mix(speak(sentence, voice, wpm), noise, rng)).text
            taken = parse(AnswerKind.YES_NO, heard)
            outcome = "right" if taken is meant else "asked_again" if taken is None else "wrong"
            tally[outcome] += 1
            if outcome == "wrong":
                wrong.append({"said": sentence, "heard": heard, "taken": taken, "noise": noise})
    return {"clips": sum(tally.values()), **tally, "wrong_taken": wrong}


class _BenchBackend:
    """A robot body whose speaker reaches one simulated victim and whose microphone hears the reply."""

    robot_id = "bench"

    def __init__(self, voice: VictimVoice, clock: list[float]) -> None:
        self._voice, self._clock, self._queue = voice, clock, list[SpokenAudio]()

    def speak(self, text: str) -> float:
        duration = synthesize(text).duration_s  # the robot's real espeak-ng speech length
        reply = self._voice.reply(text)
        if reply is not None:
            self._queue.append(reply)
        return duration

    def listen(self, seconds: float) -> AudioClip:
        self._clock[0] += seconds
        out = np.zeros(round(seconds * SAMPLE_RATE), dtype=np.int16)
        if self._queue:
            reply = self._queue.pop(0).samples[: out.size]
            out[: reply.size] = reply
        return AudioClip(SAMPLE_RATE, out)

    def camera(self) -> CameraFrame:
        return CameraFrame(0.0, np.zeros((2, 2, 3), dtype=np.uint8), 1.2)

    def range(self) -> RangeReading:
        return RangeReading(0.0, 1.0, 4.0)

    def imu(self) -> ImuReading:
        return ImuReading(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81))

    def controller_silence(self) -> ControllerSilentError | None:
        return None

    def command(self, cmd: VelocityCommand) -> None:
        pass

    def close(self) -> None:
        pass


def _interview(recognizer: Any, victim: SceneVictim) -> dict[str, Any]:
    clock = [0.0]
    pacing = Pacing(clock=lambda: clock[0], sleep=lambda s: clock.__setitem__(0, clock[0] + s))
    record = victim.record
    handler = Assessment("bench", recognizer, SimVitalsSensor(lambda _e: record), pacing=pacing)
    pose = Pose2D(x_m=0, y_m=0, yaw_rad=0)
    detection = PersonDetection(
        incident_id="bench", robot_id="bench", seq=0, encounter_id="e1", detector="scripted",
        bearing_rad=0.0, robot_pose=pose, confidence=1.0,
    )  # fmt: skip
    started = time.perf_counter()
    seq = iter(range(1, 1000))
    handler.handle(
        _BenchBackend(VictimVoice(victim), clock),
        Encounter("e1", detection, pose, SitePoint(x_m=1, y_m=0), 0.5),
        lambda _m: None,
        lambda: next(seq),
    )
    assert handler.last is not None
    report = handler.last.report
    return {
        "victim": victim.victim_id,
        "on_site_s": round(clock[0], 1),
        "compute_s": round(time.perf_counter() - started, 1),
        "questions_asked": len(report.transcripts),
        "complaint_category": report.complaint.category if report.complaint else None,
        "true_category": true_complaint_category(record) if record and record.complaint else None,
        "mental_status": report.mental_status,
        "age": report.age_years,
        "pain": report.pain_0_10,
    }


def _victims() -> list[SceneVictim]:
    def person(vid: str, responsive: bool, complaint: str, age: float, acuity: int) -> SceneVictim:
        record = PatientRecord(
            source="bench", acuity=acuity, age_years=age, heart_rate_bpm=100, complaint=complaint
        )
        return SceneVictim(
            victim_id=vid, x_m=1, y_m=0, posture="lying", walks=False, responsive=responsive, record=record
        )

    return [
        person("v1", True, "chest pain", 58, 2),
        person("v3", True, "my leg is broken", 34, 3),
        person("v4", True, "abd pain", 71, 3),
        person("v2", False, "unresponsive", 45, 1),
    ]


def run() -> dict[str, Any]:
    settings = SttSettings()
    started = time.perf_counter()
    recognizer = make_recognizer(settings)
    load_s = time.perf_counter() - started
    corpus = _corpus(recognizer)
    corpus_plain = _corpus(recognizer, with_question=False)
    answers = {"with_question": _answers(recognizer, True), "without_question": _answers(recognizer, False)}
    yes_no = _yes_no(recognizer)
    interviews = [_interview(recognizer, v) for v in _victims()]
    talking = [i for i in interviews if i["mental_status"] != "unresponsive"]
    return {
        "engine": recognizer.name,
        "beam_size": settings.beam_size,
        "model_load_s": round(load_s, 1),
        "corpus": corpus,
        "corpus_without_question": {
            k: corpus_plain[k] for k in ("word_error_rate", "complaint_category_accuracy")
        },
        "answers": answers,
        "yes_no": yes_no,
        "interviews": interviews,
        "mean_on_site_s_talking_victim": round(
            sum(i["on_site_s"] for i in talking) / max(1, len(talking)), 1
        ),
    }
