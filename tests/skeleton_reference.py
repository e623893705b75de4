"""An independent reference for the skeleton mappings: joint names and expected canonical joints
written out by hand from ``shared/specs/datasets.md`` (its canonical table, the NTU-25 list and
"To the canonical 16" lines, the PoseTrack keypoint list and its rules) for a few concrete inputs.
Nothing here calls the project's code, so a test against it checks the one definition
(``contract.layouts``) and every view of it (``skeleton.from_*``) against the spec itself.
"""
import numpy as np

N = np.nan
CANONICAL = ("root", "spine", "neck", "head", "left_shoulder", "left_elbow", "left_hand",
             "right_shoulder", "right_elbow", "right_hand", "left_hip", "left_knee", "left_foot",
             "right_hip", "right_knee", "right_foot")
CANONICAL_PARENTS = (-1, 0, 1, 2, 2, 4, 5, 2, 7, 8, 0, 10, 11, 0, 13, 14)

# --- NTU RGB+D: "25 joints (0-based)" and "To the canonical 16: root 0, spine 1, neck 20, ..." ----
NTU25 = ("SpineBase", "SpineMid", "Neck", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
         "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "KneeLeft", "AnkleLeft",
         "FootLeft", "HipRight", "KneeRight", "AnkleRight", "FootRight", "SpineShoulder", "HandTipLeft",
         "ThumbLeft", "HandTipRight", "ThumbRight")
NTU_PICK = (0, 1, 20, 3, 4, 5, 6, 8, 9, 10, 12, 13, 14, 16, 17, 18)

# one frame: Kinect joint i at (i, 100 + i, -i) metres, so every output row shows which joint it is
NTU_JOINTS = np.array([(i, 100 + i, -i) for i in range(25)], np.float64)
# 2 tracked, 1 inferred (observed), 0 not tracked: SpineShoulder (the neck) and WristLeft (the left
# hand) are not tracked, HandLeft is not tracked but unused, AnkleRight (the right foot) is inferred
NTU_STATE = np.array([2] * 25)
NTU_STATE[[20, 6, 7]] = 0
NTU_STATE[18] = 1
NTU_EXPECTED = np.array([
    (0, 100, 0),      # root           <- 0 SpineBase
    (1, 101, -1),     # spine          <- 1 SpineMid
    (20, 120, -20),   # neck           <- 20 SpineShoulder
    (3, 103, -3),     # head           <- 3 Head
    (4, 104, -4),     # left shoulder  <- 4 ShoulderLeft
    (5, 105, -5),     # left elbow     <- 5 ElbowLeft
    (6, 106, -6),     # left hand      <- 6 WristLeft
    (8, 108, -8),     # right shoulder <- 8 ShoulderRight
    (9, 109, -9),     # right elbow    <- 9 ElbowRight
    (10, 110, -10),   # right hand     <- 10 WristRight
    (12, 112, -12),   # left hip       <- 12 HipLeft
    (13, 113, -13),   # left knee      <- 13 KneeLeft
    (14, 114, -14),   # left foot      <- 14 AnkleLeft
    (16, 116, -16),   # right hip      <- 16 HipRight
    (17, 117, -17),   # right knee     <- 17 KneeRight
    (18, 118, -18),   # right foot     <- 18 AnkleRight
], np.float32)
NTU_EXPECTED_MASK = np.array([1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1], bool)

# --- PoseTrack / COCO-17: the 17 keypoints and "root = mean(11, 12), neck = mean(5, 6), spine =
# mean(root, neck), head = mean(1, 2) (fall back to 2, then 0), limbs ...; a derived joint is visible
# only if its sources are" ------------------------------------------------------------------------
COCO17 = ("nose", "head_bottom", "head_top", "left_ear", "right_ear", "left_shoulder", "right_shoulder",
          "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip",
          "left_knee", "right_knee", "left_ankle", "right_ankle")

# one person in image pixels (x, y down); the ears are never annotated
COCO_PERSON = np.array([
    (99, 55), (100, 70), (104, 30), (0, 0), (0, 0), (120, 100), (80, 100), (130, 140), (70, 140),
    (135, 180), (65, 180), (112, 200), (88, 204), (114, 260), (86, 260), (116, 320), (84, 320)], np.float64)
ALL_BUT_EARS = [k not in (3, 4) for k in range(17)]


def _hidden(*keypoints: int) -> list[bool]:
    return [v and k not in keypoints for k, v in enumerate(ALL_BUT_EARS)]


# frames of the same person with different keypoints hidden; a hidden keypoint's coordinates are
# NaN, so a value that leaks from it shows; unobserved canonical joints must hold 0
COCO_VISIBLE = np.array([
    ALL_BUT_EARS,
    _hidden(1, 12, 7),      # head_bottom, right hip, left elbow
    _hidden(1, 2, 5),       # both head ends, left shoulder
    _hidden(0, 1, 2),       # no head keypoint at all
])
COCO_KEYPOINTS = np.where(COCO_VISIBLE[..., None], COCO_PERSON, N)
COCO_EXPECTED = np.array([
    [  # everything seen
        (100, 202), (100, 151), (100, 100), (102, 50),          # root, spine, neck, head = mean(1, 2)
        (120, 100), (130, 140), (135, 180), (80, 100), (70, 140), (65, 180),
        (112, 200), (114, 260), (116, 320), (88, 204), (86, 260), (84, 320)],
    [  # no right hip: no root, so no spine; head falls back to head_top (2); no left elbow
        (0, 0), (0, 0), (100, 100), (104, 30),
        (120, 100), (0, 0), (135, 180), (80, 100), (70, 140), (65, 180),
        (112, 200), (114, 260), (116, 320), (0, 0), (86, 260), (84, 320)],
    [  # no left shoulder: no neck, so no spine; no head end: the nose (0)
        (100, 202), (0, 0), (0, 0), (99, 55),
        (0, 0), (130, 140), (135, 180), (80, 100), (70, 140), (65, 180),
        (112, 200), (114, 260), (116, 320), (88, 204), (86, 260), (84, 320)],
    [  # no head keypoint: no head
        (100, 202), (100, 151), (100, 100), (0, 0),
        (120, 100), (130, 140), (135, 180), (80, 100), (70, 140), (65, 180),
        (112, 200), (114, 260), (116, 320), (88, 204), (86, 260), (84, 320)],
], np.float32)
COCO_EXPECTED_MASK = np.array([
    [1] * 16,
    [0, 0, 1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 0, 1, 1],
    [1, 0, 0, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
    [1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
], bool)

# Not in the spec: head_top hidden, head_bottom seen. The spec's rule reads "fall back to 2, then 0";
# the project falls back to head_bottom (1) before the nose, as ``skeleton.from_coco17`` documents
# and its tests always asserted; the head is then head_bottom's (100, 70).
COCO_HEAD_BOTTOM_ONLY = (np.where(np.array(_hidden(2))[:, None], COCO_PERSON, N), np.array(_hidden(2)),
                         np.array((100, 70), np.float32))
