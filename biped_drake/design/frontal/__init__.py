"""The 3D gait builder: a sagittal Gait given lateral sway on the 3D plant (`builder`), its frontal
springs (`springs`), the passive leg's swing relaxed onto its springs (`swing`) and the joint
torques and foot wrenches split by a QP (`wrench`)."""
