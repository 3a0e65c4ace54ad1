"""Shared declarations of the directional-sensor aggregation cases B1 and B2."""

#: Sector names for bits 8, 4, 2, 1: front = the heading, left = +90 deg (the positive-yaw side).
SECTORS = ("front", "left", "back", "right")
YAW_RATES = (-1.0, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.0)  # rad/s, action a -> omega_a


def state_label(s: int) -> str:
    """Label of a 4-sector occupancy state: bit 8 front, 4 left (+90 deg), 2 back, 1 right (-90 deg)."""
    names = [name for bit, name in zip((8, 4, 2, 1), SECTORS, strict=True) if s & bit]
    return "+".join(names) if names else "none"


STATE_LABELS = tuple(state_label(s) for s in range(16))
ACTION_LABELS = tuple(f"turn {w:+.1f} rad/s" for w in YAW_RATES)
