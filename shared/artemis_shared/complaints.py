"""Chief complaint -> complaint category, for free text (robot transcripts, typed notes, KTAS
shorthand) and for NHAMCS reason-for-visit (RFV) codes.

The categories are unions of the NCHS Reason-for-Visit classification's 3-digit groups (the
``RFV13D`` level of NHAMCS), merged until each category is something a triage nurse would treat
alike and that a short spoken complaint can name. The robot, triage-api and the training code all
call this module, so a complaint means the same thing in training and at the victim's side.

Pure Python on purpose: the robot imports it without numpy. The rules below are our own; no code
list is copied here (the list itself lives beside the data, see ``nhamcs_ed/PROVENANCE.md``).

Text matching: the text is lower-cased, punctuation becomes space, clinical shorthand is expanded
(``abd`` -> abdominal, ``sob`` -> shortness of breath, ...), then every category's patterns are
tried. A complaint can name several categories ("chest pain and short of breath"); they are
returned most-urgent-first in the fixed ``CATEGORIES`` order, so ``primary`` picks the one that
matters most for triage.
"""

from __future__ import annotations

import importlib
import re
import unicodedata
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from typing import Any, Final

UNKNOWN: Final = "unknown"  # no complaint given (blank field, lost text, "no complaint")
OTHER: Final = "other"  # a complaint was given but no rule recognises it


@dataclass(frozen=True)
class Category:
    name: str
    description: str
    rfv_groups: tuple[tuple[int, int], ...]  # inclusive ranges of 3-digit RFV groups
    patterns: tuple[str, ...]  # regexes over normalised text (word boundaries added by us)


# Limbs and their parts, as named in complaints ("left ankle injury", "broke my wrist").
_LIMB: Final = (
    r"(arm|leg|knee|ankle|foot|feet|toe|hip|shoulder|elbow|wrist|hand|finger|thumb|thigh|forearm|femur|limb)"
)


def _g(*spans: int | tuple[int, int]) -> tuple[tuple[int, int], ...]:
    return tuple((s, s) if isinstance(s, int) else s for s in spans)


# Order = priority: the most time-critical category comes first, so "fell and now unresponsive"
# is primarily unresponsive, and "bleeding" only wins when no more specific site was named.
CATEGORIES: Final[tuple[Category, ...]] = (
    Category(
        "cardiac_arrest",
        "cardiac or respiratory arrest, CPR, drowning, dead on arrival",
        _g(4401, (5835, 5839)),
        (
            r"(cardiac|cardiopulmonary|respiratory) arrest",
            r"arrest",
            r"cpr",
            r"pulseless",
            r"no pulse",
            r"not breathing",
            r"stopped breathing",
            r"apnea",
            r"apnoea",
            r"drown\w*",
            r"dead on arrival",
            r"doa",
        ),
    ),
    Category(
        "unresponsive_altered",
        "unconscious, altered or decreased consciousness, confusion",
        _g((5840, 5842), 1215),
        (
            r"unconscious\w*",
            r"unresponsive",
            r"not responding",
            r"mental(ity)? (change|status)",
            r"altered",
            r"confus\w*",
            r"mentality",
            r"drowsy",
            r"letharg\w*",
            r"obtunded",
            r"stupor\w*",
            r"delirium",
            r"disorient\w*",
            r"sleeping tendency",
            r"(altered|decreased|reduced|level of|state of) consciousness",
            r"decreased activity",
            r"amnesia",
            r"memory",
            r"coma\w*",
            r"(wont|will not) wake",
            r"(cant|cannot|can not|unable to) wake",
        ),
    ),
    Category(
        "seizure",
        "convulsions, seizure, epilepsy",
        _g(1205, 2360),
        (r"seiz\w*", r"sezure", r"convuls\w*", r"epilep\w*", r"fits?", r"fitting"),
    ),
    Category(
        "stroke_neuro_deficit",
        "focal weakness, speech disturbance, facial palsy, stroke",
        _g(1230, 1235, 2525),
        (
            r"stroke",
            r"cva",
            r"tia",
            r"hemipar\w*",
            r"monopar\w*",
            r"parapar\w*",
            r"paralys\w*",
            r"hemipleg\w*",
            r"motor weakness",
            r"weakness neurologic",
            r"cerebrovascular",
            r"(left|right|one|l|r) side weakness",
            r"side (motor )?weakness",
            r"(left|right|one) side (numbness|paralysis)",
            r"arm weakness",
            r"leg weakness",
            r"weakness (of|in) (the )?"
            r"(left|right|arm|leg|face)",
            r"dysarthria",
            r"slurr\w*",
            r"aphasia",
            r"speech (disturbance|problem|difficult\w*)",
            r"(cant|cannot|can not|unable to) (speak|talk)",
            r"facial (palsy|droop\w*|numbness|paralysis)",
            r"(cant|cannot|can not|unable to) move (my |his |her |the )?(left |right )?(arm|leg|side)s?",
            r"face (droop\w*|numb)",
        ),
    ),
    Category(
        "breathing_difficulty",
        "shortness of breath, dyspnoea, wheeze, asthma, COPD",
        _g((1415, 1430), 2620, 2625),
        (
            r"dyspn\w*",
            r"short(ness)? (of|on) breath",
            r"breathless\w*",
            r"(cant|cannot|can not|unable to) breathe?",
            r"difficult\w* (in )?breath\w*",
            r"trouble breath\w*",
            r"hard to breathe?",
            r"breathing (problems?|difficult\w*|hard)",
            r"wheez\w*",
            r"asthma\w*",
            r"copd",
            r"emphysema",
            r"desaturation",
            r"low (oxygen|saturation|sat)",
            r"hyperventilat\w*",
            r"orthopnea",
            r"chok\w*",
            r"suffocat\w*",
            r"gasping",
            r"respiratory distress",
            r"pneumothorax",
            r"stridor",
        ),
    ),
    Category(
        "violence_assault",
        "assault, gunshot or stab wound, abuse, sexual assault",
        _g(5815, 5830),
        (
            r"assault\w*",
            r"attacked",
            r"beaten",
            r"beat up",
            r"punch\w*",
            r"kick(ed)?",
            r"stab\w*",
            r"gunshot",
            r"gun shot",
            r"(been|got|was) shot",
            r"shot (in|by|at)",
            r"gsw",
            r"rape\w*",
            r"sexual (violence|abuse|assault)",
            r"(child|elder|domestic|physical) abuse",
            r"violence",
            r"fight\w*",
        ),
    ),
    Category(
        "suicidal_self_harm",
        "suicide attempt, suicidal ideation, self-harm, intentional overdose",
        _g(5818, 5820),
        (
            r"suicid\w*",
            r"self (harm|injur\w*|mutilat\w*)",
            r"kill (myself|himself|herself)",
            r"cut (myself|my wrists?)",
            r"intentional overdose",
            r"overdose intentional",
        ),
    ),
    Category(
        "chest_pain",
        "chest pain or pressure, heart pain, ischaemic heart disease",
        _g(1050, 1265, 2515),
        (
            r"chest (wall )?(pain|discomfort|pressure|tight\w*|hurts?|ache|burning)",
            r"(pain|discomfort|pressure|tightness) (in|on|of) (the |my )?chest",
            r"(?<!congestion in )chest(?! (congestion|cold|infection))",
            r"angina",
            r"heart (attack|pain)",
            r"myocardial",
            r"rib pain",
        ),
    ),
    Category(
        "palpitations_cardiac",
        "palpitations, abnormal heartbeat, other heart disease",
        _g(1260, 1270, 1280, 2500, 2520, 2530, 2535, 2550),
        (
            r"palpitat\w*",
            r"tachycardi\w*",
            r"bradycardi\w*",
            r"heart (racing|pounding|beat\w*|"
            r"problem|failure|flutter\w*)",
            r"racing heart",
            r"irregular (heart|pulse)",
            r"arrhythmi\w*",
            r"atrial fib\w*",
            r"afib",
            r"heartbeat",
            r"(heart|circulatory) disease",
        ),
    ),
    Category(
        "blood_pressure",
        "hypertension, high or low blood pressure",
        _g(2505, 2510, 3320),
        (r"hypertensi\w*", r"hypotensi\w*", r"(high|low|elevated) blood pressure", r"blood pressure"),
    ),
    Category(
        "burn",
        "burns of any site and degree, sunburn",
        _g((5705, 5750)),
        (r"burns?", r"burned", r"burnt", r"scald\w*", r"sunburn\w*"),
    ),
    Category(
        "environmental_exposure",
        "heat, cold, smoke, chemical or blast exposure, electrocution",
        _g((5920, 5922)),
        (
            r"hypotherm\w*",
            r"hypertherm\w*",
            r"heat (stroke|exhaustion)",
            r"frostbite",
            r"(smoke|gas|chemical|toxic) inhal\w*",
            r"electr\w* (shock|injury)",
            r"electrocut\w*",
            r"chemical (exposure|spill)",
            r"gas exposure",
            r"exposure",
            r"explosion",
            r"blast",
        ),
    ),
    Category(
        "intoxication_poisoning",
        "alcohol or drug intoxication, overdose, poisoning, withdrawal",
        _g(1140, 1145, 1150, 2320, 2321, 4518, (5900, 5916), 5925),
        (
            r"intoxicat\w*",
            r"drunk\w*",
            r"alcohol\w*",
            r"overdos\w*",
            r"poison\w*",
            r"drug (ingestion|use|abuse|intoxication)",
            r"(drug|pill|chemical|poison|bleach) ingest\w*",
            r"withdrawal",
            r"detox\w*",
            r"took too many",
            r"substance",
            r"adverse (effect|reaction) (of|to) (drug|medication)",
        ),
    ),
    Category(
        "head_neck_injury",
        "head, face, neck or spine injury (fracture, contusion, unspecified)",
        _g(5005, 5010, 5105, 5405, 5505),
        (
            r"(head|facial|face|neck|spine|spinal|skull|scalp|nasal|nose) (injury|trauma|contusion|"
            r"fracture|bruise|wound)",
            r"(injury|trauma|contusion|fracture)( \w+){0,3} (of|to) (the )?(head|face|"
            r"neck|spine|skull|nose)",
            r"hit (my |his |her |the )?head",
            r"head (hit|struck)",
            r"concuss\w*",
            r"head trauma",
            r"whiplash",
            r"(jaw|mandible|tmj) dislocat\w*",
            r"dislocat\w* (of )?(the )?jaw",
        ),
    ),
    Category(
        "wound_laceration",
        "lacerations, cuts, puncture wounds, open wounds",
        _g((5205, 5325)),
        (
            r"lacerat\w*",
            r"lac",
            r"cuts?",
            r"open wound",
            r"wound",
            r"puncture\w*",
            r"scratch\w*",
            r"skin defect",
            r"needle ?stick",
            r"gash",
            r"impaled",
        ),
    ),
    Category(
        "trunk_injury",
        "chest, abdomen or back injury",
        _g(5015, 5110, 5415, 5515, 5520),
        (
            r"(chest|abdomen|abdominal|back|rib|trunk|pelvi\w*) (injury|trauma|contusion|fracture|"
            r"bruise)",
            r"(injury|trauma) (of|to) (the )?(chest|abdomen|back|ribs?)",
            r"broken ribs?",
            r"rib fracture",
        ),
    ),
    Category(
        "limb_injury",
        "fractures, sprains, contusions and injuries of arms, legs, hands, feet",
        _g((5020, 5045), (5115, 5125), 5420, 5425, (5525, 5570)),
        (
            _LIMB + r" (injury|trauma|fracture|sprain|contusion|bruise|dislocation|deformity)",
            r"(injury|fracture|sprain|dislocation|trauma)( \w+){0,3} (of |to |in )?(the |my )?"
            r"(left |right |both )?" + _LIMB,
            r"broken (bone|" + _LIMB[1:],
            _LIMB + r" (is |was )?broken",
            r"broke (my |his |her )?" + _LIMB,
            r"sprain\w*",
            r"twist\w*",
            r"dislocat\w*",
            r"crush\w*",
            r"amputat\w*",
        ),
    ),
    Category(
        "accident_fall",
        "motor vehicle accident, fall, accident not otherwise specified",
        _g(5805, 5810),
        (
            r"mva",
            r"mvc",
            r"motor vehicle",
            r"car (accident|crash)",
            r"crash\w*",
            r"collision",
            r"hit by",
            r"run over",
            r"accident\w*",
            r"(collapsed|fell) on",
            r"trapped",
            r"pinned",
            r"rubble",
            r"debris",
            r"fall\w*",
            r"fell",
            r"slip(ped)?",
            r"trip(ped)?",
        ),
    ),
    Category(
        "injury_other",
        "injury, fracture, contusion not otherwise specified; late effects",
        _g(5050, 5130, 5430, 5575, 5800),
        (
            r"injur\w*",
            r"trauma\w*",
            r"fractur\w*",
            r"broken",
            r"bruis\w*",
            r"contusion\w*",
            r"abrasion\w*",
            r"hurt myself",
        ),
    ),
    Category(
        "gi_bleeding",
        "vomiting blood, blood in stool, rectal bleeding",
        _g(1580),
        (
            r"hematemesis",
            r"haematemesis",
            r"melena",
            r"melaena",
            r"hematochezia",
            r"(vomit\w*|throwing up) blood",
            r"blood(y)? (in )?(stool|vomit|poop)",
            r"black stools?",
            r"(rectal|anal) bleed\w*",
            r"(gi|gastrointestinal) bleed\w*",
        ),
    ),
    Category(
        "allergy",
        "allergic reaction, hives, anaphylaxis",
        _g(1090, 4100),
        (
            r"allerg\w*",
            r"anaphyla\w*",
            r"urticari\w*",
            r"hives",
            r"angioedema",
            r"swollen (tongue|lips?|throat)",
        ),
    ),
    Category(
        "headache",
        "headache, migraine",
        _g(1207, 1210, 2365),
        (
            r"headache\w*",
            r"head ?ache",
            r"migraine\w*",
            r"head pain",
            r"pain (in|of) (the |my )?"
            r"head",
            r"head hurts?",
            r"ha",
            r"h headache",
            r"cephalalgia",
        ),
    ),
    Category(
        "syncope",
        "fainting, near-fainting",
        _g(1030),
        (
            r"syncop\w*",
            r"faint\w*",
            r"passed out",
            r"loss of consciousness",
            r"lost consciousness",
            r"collapsed?(?! on)",
            r"black(ed)? ?out",
            r"near syncope",
        ),
    ),
    Category(
        "dizziness",
        "dizziness, vertigo, light-headedness",
        _g(1225),
        (r"dizz\w*", r"vertigo", r"light ?head\w*", r"giddy", r"spinning", r"off balance"),
    ),
    Category(
        "neuro_other",
        "numbness, tingling, involuntary movement, other nervous-system symptoms",
        _g(1200, 1220, 1240, 1095, 1096, (2350, 2370)),
        (
            r"numb\w*",
            r"tingl\w*",
            r"loss of feeling",
            r"motor functions?",
            r"paresthes\w*",
            r"sensory",
            r"tremor\w*",
            r"involuntary",
            r"twitch\w*",
            r"parkinson\w*",
            r"multiple sclerosis",
        ),
    ),
    Category(
        "fever_infection",
        "fever, chills, sepsis, infection not otherwise specified",
        _g(1005, 1010, 1012, 1085, (2005, 2035), 5935),
        (
            r"fever\w*",
            r"febrile",
            r"chill\w*",
            r"rigor\w*",
            r"sepsis",
            r"septic",
            r"(?<!\w\s)infection(?! of)",
            r"high temperature",
            r"(feeling|feel) hot",
            r"f c",
            r"pyrexia",
        ),
    ),
    Category(
        "respiratory_infection",
        "cough, cold, flu, sputum, bronchitis, pneumonia",
        _g(1400, (1435, 1450), 1470, 1475, 1485, 2600, 2610, 2630, 2635, 2640),
        (
            r"cough\w*",
            r"coughing",
            r"colds?",
            r"common cold",
            r"flu",
            r"influenza",
            r"uri",
            r"sputum",
            r"phlegm",
            r"hemoptysis",
            r"bronchit\w*",
            r"pneumon\w*",
            r"congest\w*",
            r"sneez\w*",
            r"runny nose",
            r"covid\w*",
            r"corona\w*",
            r"virus",
            r"viral",
            r"respiratory (infection|disease)\w*",
            r"lung\w*",
        ),
    ),
    Category(
        "gi_nausea_vomiting",
        "nausea, vomiting, heartburn, gastroenteritis",
        _g(1525, 1530, 1535, 1540, 1570, 1575, 2650),
        (
            r"nause\w*",
            r"vomit\w*",
            r"throwing up",
            r"threw up",
            r"emesis",
            r"heartburn",
            r"indigestion",
            r"dyspepsia",
            r"hiccups?",
            r"gastroenter\w*",
            r"stomach (bug|flu)",
            r"reflux",
        ),
    ),
    Category(
        "abdominal_pain",
        "abdominal or flank pain, distension, appendicitis, hernia, liver",
        _g(1545, 1565, 1610, 1615, (2655, 2675)),
        (
            r"abdom\w*",
            r"abd",
            r"stomach",
            r"belly",
            r"tummy",
            r"epigastr\w*",
            r"periumbilical",
            r"(ruq|luq|rlq|llq)",
            r"(upper|lower|right|left) quadrant",
            r"flank",
            r"groin",
            r"append\w*",
            r"hernia",
            r"ascites",
            r"jaundice",
            r"liver",
            r"distension",
            r"distended",
            r"colic",
        ),
    ),
    Category(
        "bowel",
        "diarrhoea, constipation, anorectal symptoms",
        _g(1585, 1590, 1595, 1600, 1605, 2545),
        (
            r"diarrh\w*",
            r"constipat\w*",
            r"loose stools?",
            r"hemorrhoid\w*",
            r"anal",
            r"rectal",
            r"anus",
            r"bowel",
            r"flatulence",
        ),
    ),
    Category(
        "urinary",
        "urinary symptoms, haematuria, retention, kidney, catheter problems",
        _g((1640, 1680), 2700, 2705, 4510),
        (
            r"urin\w*",
            r"dysuria",
            r"hematuria",
            r"haematuria",
            r"voiding",
            r"void",
            r"bladder",
            r"kidney(?! dialysis)",
            r"renal",
            r"uti",
            r"oliguria",
            r"anuria",
            r"pee\w*",
            r"foley",
            r"catheter",
        ),
    ),
    Category(
        "pregnancy",
        "problems of pregnancy, labour, postpartum",
        _g(1790, 1791, 2735, (3200, 3215), 3520),
        (
            r"pregnan\w*",
            r"labou?r",
            r"contraction\w*",
            r"miscarr\w*",
            r"pprom",
            r"prom",
            r"postpartum",
            r"waters broke",
            r"gestation\w*",
            r"obstetric\w*",
        ),
    ),
    Category(
        "reproductive",
        "vaginal bleeding, pelvic, menstrual, genital and breast symptoms",
        _g((1700, 1775), 1795, (1800, 1825), 2140, (2710, 2730), 2955, 3220, 3225, (3500, 3515)),
        (
            r"vagina\w*",
            r"pelvi\w*",
            r"menstru\w*",
            r"period",
            r"menorrh\w*",
            r"uter\w*",
            r"ovar\w*",
            r"gyn\w*",
            r"penis",
            r"penile",
            r"erection",
            r"priapism",
            r"scrot\w*",
            r"testi\w*",
            r"prostat\w*",
            r"breast\w*",
            r"genital\w*",
            r"std",
            r"sti",
        ),
    ),
    Category(
        "eye",
        "eye pain, injury, foreign body, vision problems",
        _g((1305, 1340), (2400, 2420), 3230, 4515, 5410, 5510, 5600),
        (
            r"eyes?",
            r"ocular",
            r"eyelids?",
            r"vision",
            r"visual",
            r"diplopia",
            r"blind\w*",
            r"conjunctiv\w*",
            r"pinkeye",
        ),
    ),
    Category(
        "foreign_body",
        "foreign body in nose, skin, digestive or airway tract",
        _g((5605, 5620)),
        (r"foreign body", r"fb", r"swallowed (a |an )?\w+", r"stuck in"),
    ),
    Category(
        "ent_dental",
        "ear, nose, throat, mouth, teeth, jaw; nosebleed",
        _g((1345, 1365), 1405, 1410, 1455, 1460, 1480, (1500, 1520), 2450, 2455, 2605),
        (
            r"ears?",
            r"earache\w*",
            r"otalgia",
            r"otitis",
            r"hearing",
            r"tinnitus",
            r"nose",
            r"nasal",
            r"epistaxis",
            r"nosebleed",
            r"sinus\w*",
            r"throat",
            r"sore ?throat",
            r"tonsil\w*",
            r"pharyn\w*",
            r"teeth",
            r"tooth\w*",
            r"dental",
            r"gum",
            r"gingiv\w*",
            r"jaw",
            r"tmj",
            r"mandib\w*",
            r"mouth",
            r"oral",
            r"lips?",
            r"chin",
            r"cheek",
            r"fac(e|ial) (pain|swelling|painful)",
            r"(pain|swelling|edema) fac(e|ial)",
            r"tongue",
            r"swallow\w*",
            r"dysphagia",
            r"voice",
            r"hoarse\w*",
        ),
    ),
    Category(
        "bleeding",
        "bleeding or haemorrhage from a site not named above",
        _g(1070),
        (r"bleed\w*", r"h(a)?emorrhag\w*", r"blood(?! (pressure|sugar|test|glucose))\w*"),
    ),
    Category(
        "skin",
        "rash, itch, skin infection, abscess, cellulitis, lesion, swelling of skin",
        _g((1830, 1895), (2800, 2825), 2201),
        (
            r"rash\w*",
            r"itch\w*",
            r"prurit\w*",
            r"skin",
            r"cellulitis",
            r"abscess\w*",
            r"boil\w*",
            r"lesion\w*",
            r"eruption",
            r"papule\w*",
            r"blister\w*",
            r"eczema",
            r"dermatit\w*",
            r"wart\w*",
            r"redness",
            r"ulcer",
        ),
    ),
    Category(
        "bites_stings",
        "insect, animal or human bites, stings",
        _g(5755, 5760),
        (r"bites?", r"bitten", r"stings?", r"stung", r"bee", r"wasp", r"snake", r"spider", r"tick"),
    ),
    Category(
        "back_neck_pain",
        "neck, back and low back pain",
        _g(1900, 1905, 1910),
        (
            r"back ?(pain|ache|hurts?|problem|spasm)",
            r"backache",
            r"lbp",
            r"lumbago",
            r"(low|lower|upper) back",
            r"neck (pain|stiff\w*|hurts?|swelling)",
            r"stiff neck",
            r"coccy\w*",
            r"sciatica",
            r"pain (in )?(the |my )?(low |lower |upper )?(back|neck)",
        ),
    ),
    Category(
        "limb_joint_pain",
        "pain, swelling or weakness of limbs, joints and muscles; gout",
        _g((1915, 1980), (2900, 2910), 2210),
        (
            r"(arm|leg|knee|ankle|foot|feet|toe|hip|shoulder|elbow|wrist|hand|finger|thumb|thigh|"
            r"calf|forearm|limb|joint|muscle|buttock)s?",
            r"myalgia",
            r"arthr\w*",
            r"gout",
            r"cramp\w*",
            r"sprain",
        ),
    ),
    Category(
        "weakness_fatigue",
        "general weakness, tiredness, feeling ill",
        _g(1015, 1020, 1025),
        (
            r"weak\w*",
            r"tired\w*",
            r"fatigue\w*",
            r"exhaust\w*",
            r"malaise",
            r"ill feeling",
            r"feel\w* (ill|sick|unwell|bad)",
            r"unwell",
            r"lethargy",
        ),
    ),
    Category(
        "psychiatric",
        "anxiety, depression, psychosis, hallucinations, behavioural problems",
        _g((1100, 1135), 1155, 1160, 1165, (2300, 2315), 2325, 2330, 3130, 4410),
        (
            r"anxi\w*",
            r"panic\w*",
            r"depress\w*",
            r"hallucinat\w*",
            r"delusion\w*",
            r"psych\w*",
            r"agitat\w*",
            r"behavi\w*",
            r"aggressi\w*",
            r"paranoi\w*",
            r"insomnia",
            r"mood",
            r"manic",
            r"mania",
            r"nervous\w*",
            r"stress\w*",
        ),
    ),
    Category(
        "metabolic_endocrine",
        "diabetes, blood sugar, thyroid, electrolytes",
        _g(2200, 2205, 2215, 3310, 6100),
        (
            r"diabet\w*",
            r"(blood )?sugar",
            r"glucose",
            r"hypoglyc\w*",
            r"hyperglyc\w*",
            r"bst",
            r"bsl",
            r"thyroid\w*",
            r"hyperkal\w*",
            r"hypokal\w*",
            r"hyponat\w*",
            r"dehydrat\w*",
            r"electrolyte\w*",
        ),
    ),
    Category(
        "oncology_hematology",
        "cancer, chemotherapy, anaemia, other blood disease",
        _g((2100, 2135), 2145, 2150, 2250, 2255, 4415, 4425, 1275),
        (
            r"cancer",
            r"tumou?r",
            r"malignan\w*",
            r"chemo\w*",
            r"anemi\w*",
            r"anaemi\w*",
            r"low (hb|hemoglobin|haemoglobin)",
            r"leuk\w*",
            r"lymphoma",
            r"oncolog\w*",
            r"swollen glands?",
        ),
    ),
    Category(
        "general_pain",
        "pain not referable to a specific body system, general symptoms",
        _g((1035, 1046), 1055, 1060, 1065, 1066, 1075, 1080),
        (
            r"pain\w*",
            r"ache\w*",
            r"aching",
            r"hurts?",
            r"sore\w*",
            r"swell\w*",
            r"swollen",
            r"edema",
            r"oedema",
            r"sweat\w*",
            r"weight loss",
            r"mass",
            r"lump",
        ),
    ),
    Category(
        "procedure_followup",
        "device or tube problem, medication, procedure, follow-up, tests",
        _g(
            (3100, 3105),
            (3235, 3415),
            3525,
            3530,
            3535,
            4110,
            4111,
            4115,
            4200,
            4205,
            (4400, 4405),
            4420,
            (4500, 4507),
            (4520, 4800),
            5930,
            (6100, 7140),
        ),
        (
            r"medication\w*",
            r"prescription\w*",
            r"refill\w*",
            r"follow ?up",
            r"check ?up",
            r"tube",
            r"peg",
            r"ptbd",
            r"avf",
            r"fistula",
            r"dialysis",
            r"shunt",
            r"stoma",
            r"malfunction\w*",
            r"tapping",
            r"suture\w*",
            r"stitch\w*",
            r"dressing",
            r"cast",
            r"removal",
            r"change",
            r"injection",
            r"iv",
            r"lab\w*",
            r"tests?",
            r"testing",
            r"results?",
            r"copy",
            r"exam\w*",
            r"x ray",
            r"ct",
            r"mri",
            r"film",
            r"w u",
            r"work ?up",
            r"post ?op\w*",
            r"surg\w*",
            r"transplant",
            r"vaccin\w*",
            r"certificate",
        ),
    ),
)

# Catch-all categories ("pain", "injury", "weak", "tube"): they only stand when nothing more
# specific was named, so "ankle injury" is a limb injury and not also an unspecified one.
FALLBACKS: Final = frozenset({"general_pain", "injury_other", "weakness_fatigue", "procedure_followup"})

CATEGORY_NAMES: Final[tuple[str, ...]] = (*(c.name for c in CATEGORIES), OTHER, UNKNOWN)

# RFV codes whose 3-digit group is too broad for triage: the 5-digit code decides.
_RFV_CODE_OVERRIDES: Final[dict[int, str]] = {
    10551: "chest_pain",  # rib pain is chest-wall pain to a triage nurse
    10552: "abdominal_pain",  # side / flank pain
    10553: "abdominal_pain",  # groin pain
    10554: "ent_dental",  # facial pain
    12352: "stroke_neuro_deficit",  # slurring
    14051: "ent_dental",  # nosebleed
    14701: "respiratory_infection",  # coughing up blood stays with the cough group
    16052: "gi_bleeding",  # anal-rectal bleeding
    16401: "urinary",  # haematuria
    58154: "violence_assault",  # gunshot wound
    58201: "suicidal_self_harm",  # intentional overdose
}

# Shorthand seen in ED notes and KTAS records, expanded before matching (whole words only).
_ABBREVIATIONS: Final[dict[str, str]] = {
    "abd": "abdominal",
    "abdo": "abdominal",
    "sob": "shortness of breath",
    "doe": "dyspnea",
    "cp": "chest pain",
    "loc": "loss of consciousness",
    "lt": "left",
    "rt": "right",
    "rigth": "right",
    "n v": "nausea vomiting",
    "dz": "dizziness",
    "lbp": "low back pain",
    "gw": "general weakness",
    "g w": "general weakness",
    "mvc": "motor vehicle accident",
    "mva": "motor vehicle accident",
    "tbi": "head injury",
    "ams": "altered mental status",
    "uti": "urinary infection",
    "hx": "history",
    "ptx": "pneumothorax",
    "sz": "seizure",
    "ha": "headache",
    "movt": "movement",
    "sx": "symptom",
    "w": "with",
    "bp": "blood pressure",
    "hr": "heart rate",
    "htn": "hypertension",
    "dm": "diabetes",
    "fx": "fracture",
    "lac": "laceration",
    "f c": "fever chills",
    "c s": "cough sputum",
}

_WORD_RE: Final = re.compile(r"[^a-z0-9]+")
_NO_COMPLAINT_RE: Final = re.compile(
    r"^(none|no complaints?|nothing|n a|na|unknown|nil|(i am|im) (fine|ok|okay|alright))$"
)


# The expansions as whole-word replacements, applied in the table's order, each with the first word of
# its shorthand: a replacement whose first word the text does not hold changes nothing (no expansion
# writes a word that begins a shorthand), so only those whose first word is there are made.
_EXPANSIONS: Final = tuple(
    (short.split(" ")[0], f" {short} ", f" {long} ") for short, long in _ABBREVIATIONS.items()
)
_SHORTHAND_FIRST_WORDS: Final = frozenset(first for first, _, _ in _EXPANSIONS)


# ASCII text (nearly every complaint) is cleaned by one byte-table pass instead of a regex: every
# byte but [a-z0-9] becomes a space and an apostrophe is dropped; ``split`` then drops the runs.
_ASCII_WORD_BYTES: Final = bytes(
    code if chr(code) in "abcdefghijklmnopqrstuvwxyz0123456789" else 0x20 for code in range(256)
)


# Apostrophes as phones and speech engines write them: split at one ("won’t" as "won t"), the
# complaint named no category, and "he won’t wake up" was answered less urgently than "won't".
_APOSTROPHES: Final = str.maketrans("", "", "'\u2019\u2018\u02bc")


def _plain_words(text: str) -> str:
    lowered = text.lower()
    if lowered.isascii():
        return b" ".join(lowered.encode("ascii").translate(_ASCII_WORD_BYTES, b"'").split()).decode("ascii")
    # NFKC first: fullwidth letters (an East Asian keyboard) become the letters they are
    folded = unicodedata.normalize("NFKC", text).lower().translate(_APOSTROPHES)
    return _WORD_RE.sub(" ", folded).strip()


def normalise(text: str) -> str:
    """Lower-case, strip punctuation and expand shorthand, so patterns see plain words.

    Words of [a-z0-9] are left apart by single spaces and every expansion is such words, so no run
    of spaces is left to collapse."""
    words = _plain_words(text)
    present = _SHORTHAND_FIRST_WORDS.intersection(words.split(" "))
    if not present:
        return words
    padded = f" {words} "
    for first, short, long in _EXPANSIONS:
        if first in present:
            padded = padded.replace(short, long)
    return padded.strip()


@cache
def _compiled() -> tuple[tuple[str, re.Pattern[str]], ...]:
    return tuple((c.name, re.compile(r"\b(?:" + "|".join(c.patterns) + r")\b")) for c in CATEGORIES)


# --- the one-pass scan behind ``primary`` ---------------------------------------------------------
#
# ``categories`` searches the text once per category (49 scans of the whole text, ~30 us). A category
# matches iff one of its patterns matches at some word boundary, and a pattern can only match where
# the text holds one of the characters its match can begin with. So at each boundary only the
# patterns that can begin with the character there are tried, grouped by category in rank order:
# the first group that matches is the most urgent category starting at that boundary. When every
# pattern begins with a letter or digit, the boundaries that matter are the starts of words, and
# what each word allows there is remembered (the word memo below).

_NOTHING: Final = 1 << 30
_BOUNDARY_RE: Final = re.compile(r"\b")
# Rank = ``categories`` order: specific categories most-urgent-first, then the fallbacks.
_BY_RANK: Final[tuple[str, ...]] = tuple(
    sorted((c.name for c in CATEGORIES), key=lambda name: (name in FALLBACKS, CATEGORY_NAMES.index(name)))
)
_GROUP_RANK: Final = {f"r{rank}": rank for rank in range(len(_BY_RANK))}

# (characters a match can begin with, None when unbounded; whether it can match the empty string)
_First = tuple[frozenset[str] | None, bool]


def _first_chars(items: Any) -> _First:
    """First characters of a parsed regex sequence. Any construct not handled is unbounded: too
    wide a set only costs time, never a wrong answer."""
    chars: frozenset[str] = frozenset()
    for op, arg in items:
        name = getattr(op, "name", "")
        if name in ("AT", "ASSERT", "ASSERT_NOT"):  # zero-width: the next item begins the match
            continue
        first, empty = _first_of_item(name, arg)
        if first is None:
            return None, False
        chars |= first
        if not empty:
            return chars, False
    return chars, True


def _first_of_item(name: str, arg: Any) -> _First:
    if name == "LITERAL":
        return frozenset({chr(arg)}), False
    if name == "IN":
        return _charset(arg), False
    if name == "SUBPATTERN" and not arg[1] & re.IGNORECASE:  # (?i:...) would match other cases
        return _first_chars(arg[-1])
    if name == "BRANCH":
        branches = [_first_chars(branch) for branch in arg[1]]
        if any(first is None for first, _ in branches):
            return None, False
        return frozenset().union(*(first or () for first, _ in branches)), any(e for _, e in branches)
    if name in ("MAX_REPEAT", "MIN_REPEAT", "POSSESSIVE_REPEAT"):
        low, _, body = arg
        first, empty = _first_chars(body)
        return first, empty or low == 0
    return None, False


def _charset(items: Any) -> frozenset[str] | None:
    chars: set[str] = set()
    for op, arg in items:
        name = getattr(op, "name", "")
        if name == "LITERAL":
            chars.add(chr(arg))
        elif name == "RANGE" and arg[1] - arg[0] < 256:
            chars.update(map(chr, range(arg[0], arg[1] + 1)))
        else:  # NEGATE, CATEGORY (\w, \s ...), wide ranges
            return None
    return frozenset(chars)


def _pattern_first(pattern: str) -> frozenset[str] | None:
    """Where a match of ``pattern`` can begin; None: anywhere (unbounded, or it can match empty)."""
    try:
        parsed = _sre_parser().parse(pattern)
        first, empty = _first_chars(parsed)
        ignore_case = parsed.state.flags & re.IGNORECASE
    except Exception:  # another Python's parser, of another shape: no bound, still correct
        return None
    return None if empty or ignore_case else first


def _sre_parser() -> Any:
    # The stdlib's own regex parser (``sre_parse`` until 3.10, whose import now warns). Private,
    # hence the fallback above: should it change shape, every pattern is simply tried everywhere.
    return importlib.import_module("re._parser")


def _bucket(patterns: list[tuple[str, str]]) -> re.Pattern[str]:
    """One regex over (category, pattern) pairs: a group per category, in rank order, so the
    first group that matches is the most urgent category; none at all never matches."""
    by_rank: dict[int, list[str]] = {}
    for name, pattern in patterns:
        by_rank.setdefault(_BY_RANK.index(name), []).append(pattern)
    groups = [f"(?P<r{rank}>(?:{'|'.join(alts)})\\b)" for rank, alts in sorted(by_rank.items())]
    return re.compile("|".join(groups) if groups else r"(?!)")


@cache
def _buckets() -> tuple[dict[str, re.Pattern[str]], re.Pattern[str], bool]:
    """Per first character, the regex to try there; the one for any other character; and whether
    only the first characters of words need trying (every pattern begins with a letter or digit)."""
    bounded: dict[str, list[tuple[str, str]]] = {}
    unbounded: list[tuple[str, str]] = []
    for category in CATEGORIES:
        for pattern in category.patterns:
            first = _pattern_first(pattern)
            for char in first or ():
                bounded.setdefault(char, []).append((category.name, pattern))
            if first is None:
                unbounded.append((category.name, pattern))
    by_char = {char: _bucket(pairs + unbounded) for char, pairs in bounded.items()}
    words_only = not unbounded and all(char.isascii() and char.isalnum() for char in by_char)
    return by_char, _bucket(unbounded), words_only


# --- the word memo behind the scan ------------------------------------------------------------------
#
# Most patterns can only match inside one word (letters, digits, ``\w``): whether such a pattern
# matches at a word's start depends on that word alone, so the best rank among them is worked out
# once per distinct word and remembered. Complaint texts are new far more often than their words.
# The other patterns (several words, look-arounds) are still tried as regexes at the word's start,
# but only those whose first word can be this word, also worked out once per word.

_WORD_LOCAL_CHARS: Final = frozenset("abcdefghijklmnopqrstuvwxyz0123456789|()?*+{},[]-")
_MEMO_LIMIT: Final = 100_000  # distinct words remembered before the memo starts again


def _only_word_characters(pattern: str) -> bool:
    """True if ``pattern`` can only ever match [a-z0-9]: no space, dot, anchor, look-around or escape
    but ``\\w`` and ``\\d``. Conservative: a pattern it cannot vouch for is treated as contextual. No
    range between two of the allowed characters reaches the space, which sorts below them all."""
    plain = pattern.replace("(?:", "(").replace("\\w", "").replace("\\d", "")
    return set(plain) <= _WORD_LOCAL_CHARS


def _is_word_local(pattern: str) -> bool:
    """Every match is a non-empty run of [a-z0-9]: whether it matches at a word's start (and ends at
    a boundary) is whether it matches that whole word."""
    return _pattern_first(pattern) is not None and _only_word_characters(pattern)


def _first_word(pattern: str) -> str | None:
    """The part of ``pattern`` before its first top-level space, when that space is required, that
    part can only match [a-z0-9] and the pattern has no top-level alternation: a match at a word's
    start then has to match that whole word with it (a space must follow it, and it cannot reach
    past one). None when no such part can be vouched for."""
    for index, char in _top_level(pattern):
        if char == "|":
            return None
        if char == " ":
            head, rest = pattern[:index], pattern[index + 1 :]
            required = not rest.startswith(("?", "*", "+", "{"))  # "sore ?throat" matches "sorethroat"
            alternation = any(c == "|" for _, c in _top_level(rest))
            return head if required and not alternation and _only_word_characters(head) else None
    return None


def _top_level(pattern: str) -> Iterator[tuple[int, str]]:
    """(index, character) of ``pattern`` outside any group, class or escape."""
    depth, in_class, escaped = 0, False, False
    for index, char in enumerate(pattern):
        if escaped:
            escaped = False
        elif char == "\\":
            escaped = True
        elif in_class:
            in_class = char != "]"
        elif char == "[":
            in_class = True
        elif char in "()":
            depth += 1 if char == "(" else -1
        elif depth == 0:
            yield index, char


@dataclass(frozen=True)
class _Contextual:
    """A pattern tried as a regex at a word's start, and what a word must be for it to match there:
    its first word (then another word must follow), or else begin with one of its literal prefixes,
    or else with one of its first characters."""

    name: str
    pattern: str
    first_word: re.Pattern[str] | None
    prefixes: tuple[str, ...] | None
    first_chars: frozenset[str] | None  # None: any

    def may_begin(self, word: str) -> bool:
        """At a word's start, with another word after it (``first_word`` needs one)."""
        if self.first_word is not None:
            return self.first_word.fullmatch(word) is not None
        if self.prefixes is not None:
            return word.startswith(self.prefixes)
        return self.first_chars is None or word[0] in self.first_chars


def _literal_prefixes(pattern: str) -> tuple[str, ...] | None:
    """The literal strings a match of ``pattern`` must begin with, cut at the first space (a word
    must begin with one of them); None when some match may begin otherwise."""
    try:
        parsed = _sre_parser().parse(pattern)
    except Exception:  # another Python's parser: no prefixes, still correct
        return None
    prefixes = None if parsed.state.flags & re.IGNORECASE else _prefixes_of(list(parsed))
    words = tuple(prefix.split(" ")[0] for prefix in prefixes or ())
    return words if words and all(words) else None


def _prefixes_of(items: Any) -> list[str]:
    """Literal prefixes of a parsed sequence: literals in a row (zero-width items skipped), then the
    prefixes of each branch of a leading group or alternation; any other item ends them."""
    out = [""]
    for op, arg in items:
        name = getattr(op, "name", "")
        if name in ("AT", "ASSERT", "ASSERT_NOT"):
            continue
        if name == "LITERAL":
            out = [prefix + chr(arg) for prefix in out]
            continue
        if name == "SUBPATTERN" and not arg[1] & re.IGNORECASE:
            out = [prefix + inner for prefix in out for inner in _prefixes_of(arg[-1])]
        elif name == "BRANCH":
            out = [prefix + inner for prefix in out for branch in arg[1] for inner in _prefixes_of(branch)]
        break
    return out


@dataclass(frozen=True)
class _WordTables:
    local: dict[str, re.Pattern[str]]  # per first character: the word-local patterns, to fullmatch a word
    contextual: tuple[_Contextual, ...]
    # The contextual patterns that may begin a word: by its first two characters where all of a
    # pattern's literal prefixes have two, else by its first character; and those with no bound.
    contextual_by_pair: dict[str, tuple[int, ...]]
    contextual_by_char: dict[str, tuple[int, ...]]
    contextual_anywhere: tuple[int, ...]

    def contextual_candidates(self, word: str) -> tuple[int, ...]:
        """Indices, in rank-table order, of the contextual patterns that may begin at ``word``."""
        pair, char = self.contextual_by_pair.get(word[:2], ()), self.contextual_by_char.get(word[0], ())
        return tuple(sorted({*pair, *char, *self.contextual_anywhere}))


@cache
def _word_tables() -> _WordTables:
    local: dict[str, list[tuple[str, str]]] = {}
    contextual: list[_Contextual] = []
    by_pair: dict[str, list[int]] = {}
    by_char: dict[str, list[int]] = {}
    anywhere: list[int] = []
    for category in CATEGORIES:
        for pattern in category.patterns:
            first = _pattern_first(pattern)
            if first is not None and _is_word_local(pattern):
                for char in first:
                    local.setdefault(char, []).append((category.name, pattern))
                continue
            head, prefixes = _first_word(pattern), _literal_prefixes(pattern)
            if prefixes is not None and all(len(prefix) >= 2 for prefix in prefixes):
                for pair in {prefix[:2] for prefix in prefixes}:
                    by_pair.setdefault(pair, []).append(len(contextual))
            elif first is not None:
                for char in first:
                    by_char.setdefault(char, []).append(len(contextual))
            else:
                anywhere.append(len(contextual))
            word_re = re.compile(head) if head is not None else None
            contextual.append(_Contextual(category.name, pattern, word_re, prefixes, first))
    return _WordTables(
        {char: _bucket(pairs) for char, pairs in local.items()},
        tuple(contextual),
        {pair: tuple(indices) for pair, indices in by_pair.items()},
        {char: tuple(indices) for char, indices in by_char.items()},
        tuple(anywhere),
    )


@cache
def _contextual_bucket(indices: tuple[int, ...]) -> re.Pattern[str]:
    contextual = _word_tables().contextual
    return _bucket([(contextual[i].name, contextual[i].pattern) for i in indices])


# Best word-local rank; the contextual regex to try when another word follows, and when it is the last.
_WordEntry = tuple[int, re.Pattern[str] | None, re.Pattern[str] | None]
_word_memo: dict[str, _WordEntry] = {}


def _learn_word(word: str) -> _WordEntry:
    tables = _word_tables()
    pattern = tables.local.get(word[0])
    found = pattern.fullmatch(word) if pattern is not None else None
    rank = _GROUP_RANK[found.lastgroup or ""] if found is not None else _NOTHING
    followed = tuple(i for i in tables.contextual_candidates(word) if tables.contextual[i].may_begin(word))
    last = tuple(i for i in followed if tables.contextual[i].first_word is None)
    entry = (
        rank,
        _contextual_bucket(followed) if followed else None,
        _contextual_bucket(last) if last else None,
    )
    if len(_word_memo) >= _MEMO_LIMIT:
        _word_memo.clear()  # bounded: a flood of made-up words cannot grow the process without end
    _word_memo[word] = entry
    return entry


def _best_by_words(norm: str) -> int:
    """Best rank over the starts of ``norm``'s words, from the memo: ``normalise`` leaves words of
    [a-z0-9] apart by single spaces, so a boundary before a letter or digit is exactly a word's start."""
    best, start, end = _NOTHING, 0, len(norm)
    for word in norm.split(" "):
        rank, followed, last = _word_memo.get(word) or _learn_word(word)
        start_next = start + len(word) + 1
        contextual = last if start_next > end else followed
        if contextual is not None and (found := contextual.match(norm, start)) is not None:
            rank = min(rank, _GROUP_RANK[found.lastgroup or ""])
        if rank < best:  # not ``min``: a call per word was a tenth of the scan
            best = rank
        start = start_next
    return best


def _best_at_boundaries(norm: str, by_char: dict[str, re.Pattern[str]], other: re.Pattern[str]) -> int:
    """Best rank over every word boundary: for tables where some pattern may begin anywhere."""
    best = _NOTHING
    for boundary in _BOUNDARY_RE.finditer(norm):
        start = boundary.start()
        found = by_char.get(norm[start : start + 1], other).match(norm, start)
        if found is not None:
            best = min(best, _GROUP_RANK[found.lastgroup or ""])
    return best


def categories(text: str | None) -> list[str]:
    """Every category the text names, most urgent first; [UNKNOWN] or [OTHER] when none."""
    if text is None:
        return [UNKNOWN]
    norm = normalise(text)
    if not norm or _NO_COMPLAINT_RE.match(norm):
        return [UNKNOWN]  # empty, only punctuation, or lost text such as "??"
    found = [name for name, pattern in _compiled() if pattern.search(norm)]
    specific = [name for name in found if name not in FALLBACKS]
    return specific or found or [OTHER]


def primary(text: str | None) -> str:
    """The single most urgent category named by the text: ``categories(text)[0]``, found in one
    pass over the text's words (what each word allows is remembered) instead of one search per
    category."""
    if text is None:
        return UNKNOWN
    norm = normalise(text)
    if not norm or _NO_COMPLAINT_RE.match(norm):
        return UNKNOWN
    by_char, other, words_only = _buckets()
    best = _best_by_words(norm) if words_only else _best_at_boundaries(norm, by_char, other)
    return OTHER if best == _NOTHING else _BY_RANK[best]


@cache
def _group_table() -> dict[int, str]:
    table: dict[int, str] = {}
    for category in CATEGORIES:
        for low, high in category.rfv_groups:
            for group in range(low, high + 1):
                table.setdefault(group, category.name)
    return table


def category_for_rfv(code: float | int | None) -> str:
    """Category of one NHAMCS RFV code (5-digit form as stored in RFV1-RFV5, e.g. 10500.0)."""
    if code is None or code != code or code <= 0:  # None, NaN, blank (-9) or 0
        return UNKNOWN
    code = int(code)
    if code in _RFV_CODE_OVERRIDES:
        return _RFV_CODE_OVERRIDES[code]
    group = code // 10
    if group in (8991, 8993, 8997, 8998, 8999):  # no English, refused care, "none", no data, illegible
        return UNKNOWN
    return _group_table().get(group, OTHER)
