"""
The README's sim_node tables against the code: every parameter of
:class:`ground_sim.runtime.node_config.SimNodeConfig` with its default, and every topic and
service that ``nodes/sim_node.py`` creates, no more and no fewer.
"""

import fnmatch
import os
import re

from ground_sim.runtime.node_config import parameter_specs

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _readme_section(title):
    with open(os.path.join(REPO, 'README.md'), encoding='utf-8') as fh:
        text = fh.read()
    start = text.index(f'\n## {title}')
    end = text.index('\n## ', start + 1)
    return text[start:end]


def _rows(section, header):
    """The table rows (lists of cells) of the table whose header row starts with ``header``."""
    lines = section.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(f'| {header} |'))
    rows = []
    for line in lines[i + 2:]:
        if not line.startswith('|'):
            break
        rows.append([c.strip() for c in line.strip('|').split('|')])
    return rows


def _names(cell):
    return re.findall(r'`([^`]+)`', cell)


def _shown(value):
    """A default as the README writes it."""
    if isinstance(value, str):
        return f"`{value}`" if value else "`''`"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and value.is_integer() and value != 0.0:
        return f'{value:.1f}'
    return str(value)


def test_parameter_table_matches_the_node_config():
    specs = {s.name: s for s in parameter_specs()}
    rows = _rows(_readme_section('Parameters'), 'parameter')
    covered = set()
    for cells in rows:
        names = _names(cells[0])
        for pattern in names:
            hits = fnmatch.filter(specs, pattern)
            assert hits, f'README parameter {pattern!r} is not a sim_node parameter'
            covered.update(hits)
        if len(names) == 1 and '*' not in names[0]:
            assert cells[1] == _shown(specs[names[0]].default), (names[0], cells[1])
        elif '*' in names[0]:
            assert {_shown(specs[h].default) for h in fnmatch.filter(specs, names[0])} == {
                cells[1]}, names[0]
    assert covered == set(specs), f'not in the README: {sorted(set(specs) - covered)}'


def _node_endpoints():
    with open(os.path.join(REPO, 'ground_sim', 'nodes', 'sim_node.py'), encoding='utf-8') as fh:
        src = fh.read()
    topics = set(re.findall(r"create_(?:publisher|subscription)\(\s*\w+,\s*f?'([^']+)'", src))
    services = set(re.findall(r"create_service\(\s*\w+,\s*'([^']+)'", src))
    return {t.replace('{n}', '<name>') for t in topics}, services


def test_topic_and_service_tables_match_the_sim_node():
    topics, services = _node_endpoints()
    section = _readme_section('Topics and QoS')
    shown = {_names(c[0])[0] for c in _rows(section, 'Topic')}
    assert shown == topics
    assert {_names(c[0])[0] for c in _rows(section, 'Service')} == services
    assert len(topics) >= 15 and len(services) == 6
