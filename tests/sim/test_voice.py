"""Simulated victims talk back (artemis_sim.voice): what they say, in which voice, and through the world."""

import numpy as np
import pytest

from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import PatientRecord, Scene, SceneVictim
from artemis_sim.voice import (
    ROBOT_VOICE,
    VICTIM_VOICES,
    VictimResponder,
    VictimVoice,
    answer_text,
    question_topic,
    speak,
    voice_for,
)

RECORD = PatientRecord(source="test", acuity=2, age_years=67, complaint="abd pain")


def victim(
    responsive: bool = True, walks: bool = False, record: PatientRecord | None = RECORD
) -> SceneVictim:
    return SceneVictim(
        victim_id="v1", x_m=3, y_m=1, posture="lying", walks=walks, responsive=responsive, record=record
    )


@pytest.mark.parametrize(
    ("question", "topic"),
    [
        ("I am a rescue robot. Help is coming. Can you hear me?", "hear"),
        ("What happened? Where does it hurt?", "complaint"),
        ("How bad is the pain, from 0 to 10?", "pain"),
        ("How old are you?", "age"),
        ("Can you raise your arm? Please raise your arm now.", "arm"),
        ("Can you walk?", "walk"),
        ("You said 6 years old. Is that right?", "age_check"),
        ("Sorry, I did not understand. You said 6 years old. Is that right?", "age_check"),
        ("Nice weather today", None),
    ],
)
def test_the_victim_understands_the_robots_questions(question: str, topic: str | None) -> None:
    assert question_topic(question) == topic


def test_a_responsive_victim_answers_from_its_record() -> None:
    person = victim(walks=True)
    complaint = answer_text(person, "What happened? Where does it hurt?")
    assert complaint == "It is abdominal pain, please help me."  # the record's "abd pain", spelled out
    assert answer_text(person, "How old are you?") == "I am 67 years old."
    assert answer_text(person, "How bad is the pain, from 0 to 10?") == "Eight out of ten."
    assert answer_text(person, "Can you walk?") == "Yes, I can walk."
    assert answer_text(victim(walks=False), "Can you walk?") == "No, I can't walk."
    assert answer_text(victim(record=None), "What happened?") == "I am hurt."
    in_words = victim(record=PatientRecord(source="t", acuity=3, complaint="My leg is broken"))
    assert answer_text(in_words, "What happened?") == "My leg is broken, please help me."


def test_a_victim_asked_back_its_age_says_yes_or_corrects_it() -> None:
    child = victim(record=PatientRecord(source="t", acuity=3, age_years=6.4, complaint="cough"))
    assert answer_text(child, "You said 6 years old. Is that right?") == "Yes, that is right."
    assert answer_text(victim(), "You said 6 years old. Is that right?") == "No. I am 67 years old."
    unknown = victim(record=PatientRecord(source="t", acuity=3, complaint="cough"))
    assert answer_text(unknown, "You said 6 years old. Is that right?") == "I don't know."


def test_an_unresponsive_victim_says_nothing_to_anything() -> None:
    quiet = victim(responsive=False)
    questions = ("Can you hear me?", "What happened?", "How old are you?", "Can you walk?")
    assert all(answer_text(quiet, q) is None for q in questions)
    assert VictimVoice(quiet).reply("Can you hear me?") is None


def test_victims_speak_in_a_voice_that_is_not_the_robots() -> None:
    voices = {voice_for(f"v{i}") for i in range(40)}
    assert ROBOT_VOICE not in voices and voices <= set(VICTIM_VOICES) and len(voices) >= 3
    assert voice_for("v7") == voice_for("v7")


def test_a_reply_is_real_audio_after_a_pause() -> None:
    voice = VictimVoice(victim(), lead_in_s=0.4)
    reply = voice.reply("How old are you?")
    assert reply is not None and reply.samples.dtype == np.int16
    lead = round(0.4 * reply.sample_rate_hz)
    assert not reply.samples[:lead].any() and np.abs(reply.samples[lead:]).max() > 1000
    mine = speak("I am 67 years old.", ROBOT_VOICE)
    assert not np.array_equal(mine.samples, reply.samples[lead:])  # another voice, not the robot's


def test_asked_again_at_once_a_victim_says_it_more_slowly_and_then_at_its_own_pace() -> None:
    voice = VictimVoice(victim(), lead_in_s=0.0)
    lengths = [len(reply.samples) for q in ("How old are you?",) * 3 if (reply := voice.reply(q))]
    assert lengths[0] < lengths[1] < lengths[2]  # 150, 125 then 100 words a minute
    walk = voice.reply("Can you walk?")
    again = voice.reply("How old are you?")  # another question came between: not a repeat
    assert walk is not None and again is not None and len(again.samples) == lengths[0]


def test_the_world_queues_the_victims_answer_and_raises_its_arm() -> None:
    from artemis_sim.world import World

    scene = Scene(name="t", seed=0, width_m=8, height_m=4, rubble=[], victims=[victim(), victim_at(6.0)])
    world = World(scene, [RobotStart("r1", 1.5, 1.0, 0.0)])
    try:
        world.speech_responder = VictimResponder()
        world.on_speech("r1", "How old are you?")
        heard = world.listen("r1", 6.0)
        assert np.abs(heard.samples).max() > 1000  # v1 answered (v2 is out of earshot)
        before = world.model.geom("victim_v1_arm").pos.copy()
        world.on_speech("r1", "Can you raise your arm? Please raise your arm now.")
        assert not np.allclose(world.model.geom("victim_v1_arm").pos, before)
        world.listen("r1", 4.0)
        assert not world.listen("r1", 1.0).samples.any()  # nothing more queued: silence
    finally:
        world.close()


def victim_at(x: float) -> SceneVictim:
    return SceneVictim(victim_id="v2", x_m=x, y_m=3.5, posture="lying", walks=False, responsive=True)
