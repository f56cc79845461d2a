"""
The ``offered_qos_profiles`` metadata of rosbag2 channels: build, write and parse it.

rosbag2 stores, per topic, the QoS profiles its publishers offered as a YAML list (bag
metadata version 9 writes the policies by name, versions <= 8 as rmw enum integers).
Written with ``yaml.safe_dump``, parsed with :func:`ground_sim.schema.parse_yaml` (the
package's one YAML reader). Pure module: no rclpy.
"""

from typing import Dict
from typing import Iterable
from typing import List
from typing import Optional
from typing import Union

import yaml

from ground_sim.schema import parse_yaml

__all__ = ['offered_qos_profiles_yaml', 'parse_offered_qos_profiles', 'qos_profile']

_INFINITE_DURATION = (9223372036, 854775807)   # RMW_DURATION_INFINITE [s, ns]

# rmw enum values (bag metadata version <= 8 stores integers) and their version 9 names.
_QOS_ENUMS = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown',
                   'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic',
                   'unknown', 'best_available'),
}


def _duration(value_ns: Optional[int]) -> Dict[str, int]:
    if value_ns is None:
        return {'sec': _INFINITE_DURATION[0], 'nsec': _INFINITE_DURATION[1]}
    if value_ns < 0:
        raise ValueError(f'QoS duration must be >= 0 ns or None (infinite), got {value_ns}')
    return {'sec': int(value_ns) // 1_000_000_000, 'nsec': int(value_ns) % 1_000_000_000}


def _enum(policy: str, value: Union[str, int]) -> str:
    names = _QOS_ENUMS[policy]
    if isinstance(value, int) and not isinstance(value, bool):
        if 0 <= value < len(names):
            return names[value]
    elif isinstance(value, str) and value.lower() in names:
        return value.lower()
    raise ValueError(f'QoS {policy} must be one of {", ".join(names)}, got {value!r}')


def qos_profile(reliability: Union[str, int] = 'reliable',
                durability: Union[str, int] = 'volatile',
                history: Union[str, int] = 'keep_last',
                depth: int = 10,
                deadline_ns: Optional[int] = None,
                lifespan_ns: Optional[int] = None,
                liveliness: Union[str, int] = 'automatic',
                liveliness_lease_duration_ns: Optional[int] = None,
                avoid_ros_namespace_conventions: bool = False) -> Dict[str, object]:
    """
    Build one offered QoS profile as rosbag2 serialises it (bag metadata version 9).

    Parameters
    ----------
    reliability, durability, history, liveliness : str or int
        rmw policy names (``'reliable'``, ``'best_effort'``, ``'transient_local'``,
        ``'volatile'``, ``'keep_last'``, ``'keep_all'``, ``'automatic'``, ...) or their
        rmw enum values.
    depth : int
        History depth [messages].
    deadline_ns, lifespan_ns, liveliness_lease_duration_ns : int or None
        Durations [ns]; None is infinite.
    avoid_ros_namespace_conventions : bool

    Returns
    -------
    dict
        Keys in rosbag2's order; feed a list of these to :func:`offered_qos_profiles_yaml`.

    """
    if int(depth) < 0:
        raise ValueError(f'QoS depth must be >= 0, got {depth}')
    return {
        'history': _enum('history', history),
        'depth': int(depth),
        'reliability': _enum('reliability', reliability),
        'durability': _enum('durability', durability),
        'deadline': _duration(deadline_ns),
        'lifespan': _duration(lifespan_ns),
        'liveliness': _enum('liveliness', liveliness),
        'liveliness_lease_duration': _duration(liveliness_lease_duration_ns),
        'avoid_ros_namespace_conventions': bool(avoid_ros_namespace_conventions),
    }


def offered_qos_profiles_yaml(profiles: Iterable[Dict[str, object]]) -> str:
    """
    Serialise offered QoS profiles to the YAML of rosbag2's ``offered_qos_profiles``.

    Parameters
    ----------
    profiles : iterable of dict
        Profiles from :func:`qos_profile`, one per publisher.

    Returns
    -------
    str
        Block YAML, keys in rosbag2's order, without a final newline (``[]`` when there is
        no profile), as rosbag2's yaml-cpp emits it.

    """
    text = yaml.safe_dump(list(profiles), sort_keys=False, default_flow_style=False)
    return text.rstrip('\n')


def parse_offered_qos_profiles(text: str) -> List[Dict[str, object]]:
    """
    Parse ``offered_qos_profiles`` YAML (bag metadata version 9 names or <= 8 integers).

    Parameters
    ----------
    text : str
        The channel metadata value; empty means no profile.

    Returns
    -------
    list of dict
        Normalised profiles (policy names as strings, durations in [ns] or None = infinite).

    Raises
    ------
    ValueError
        The text is not a list of QoS profiles.

    """
    if not text or not text.strip():
        return []
    items = parse_yaml(text, 'offered_qos_profiles', ValueError)
    if items is None:
        return []
    if not isinstance(items, list):
        raise ValueError('offered_qos_profiles is not a YAML list')
    profiles = []
    for item in items:
        if not isinstance(item, dict):
            raise ValueError('offered_qos_profiles entry is not a mapping')
        profile: Dict[str, object] = {}
        for policy in ('history', 'reliability', 'durability', 'liveliness'):
            try:
                profile[policy] = _enum(policy, item.get(policy, 'system_default'))
            except ValueError:
                profile[policy] = 'unknown'
        profile['depth'] = int(item.get('depth', 0))
        for key in ('deadline', 'lifespan', 'liveliness_lease_duration'):
            value = item.get(key) or {}
            sec, nsec = int(value.get('sec', 0)), int(value.get('nsec', 0))
            profile[key + '_ns'] = (None if (sec, nsec) == _INFINITE_DURATION
                                    else sec * 1_000_000_000 + nsec)
        profile['avoid_ros_namespace_conventions'] = bool(
            item.get('avoid_ros_namespace_conventions', False))
        profiles.append(profile)
    return profiles
