"""Formation specification: robots, wind-frame biases and the static graph (17.1.2, 17.2.3).

A formation is pure data: the ordered robot ids, each robot's bias in the wind frame
(upwind b_uw, crosswind b_cw, optionally vertical b_z, in metres before scaling) and the
undirected static edge set E. The same object classifies robots as left / centre / right,
front / back and top / bottom for the odour means of 17.1.1, 19.2 and 20.1.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Dict, FrozenSet, List, Mapping, Sequence, Tuple

import numpy as np

#: Tolerance (m) under which a bias counts as on the centre line.
CENTRE_TOLERANCE = 1e-9


@dataclasses.dataclass(frozen=True)
class Formation:
    """A formation shape and its static graph.

    Parameters
    ----------
    name : str
        Formation name, e.g. ``rectangle5``.
    robot_ids : tuple of str
        Robots in formation order (position i is robot i+1 of the thesis).
    upwind_bias : tuple of float
        b_uw per robot, m (upwind positive).
    crosswind_bias : tuple of float
        b_cw per robot, m (left of the upwind direction positive).
    vertical_bias : tuple of float
        b_z per robot, m (0 for ground robots; all zero in 2D).
    edges : frozenset of tuple of str
        Static undirected edges, each a sorted pair of robot ids.
    follower_id : str
        Robot whose odour arrives only relayed by a leader (marine follower, 24.2); ``''``.
    """

    name: str
    robot_ids: Tuple[str, ...]
    upwind_bias: Tuple[float, ...]
    crosswind_bias: Tuple[float, ...]
    vertical_bias: Tuple[float, ...]
    edges: FrozenSet[Tuple[str, str]]
    follower_id: str = ''

    @classmethod
    def from_dict(cls, spec: Mapping, where: str = 'formation') -> 'Formation':
        """Build and validate a formation from a plain mapping (parsed YAML).

        Parameters
        ----------
        spec : mapping
            Keys ``name``, ``robots``, ``upwind_bias``, ``crosswind_bias``, optional
            ``vertical_bias``, ``edges`` (list of ``[a, b]``), optional ``follower``.
        where : str
            Prefix used in error messages (file or parameter name).

        Returns
        -------
        Formation

        Raises
        ------
        ValueError
            Naming the offending field when the specification is malformed.
        """
        if not isinstance(spec, Mapping):
            raise ValueError(f'{where}: expected a mapping, got {type(spec).__name__}')
        robots = spec.get('robots')
        if (not isinstance(robots, Sequence) or isinstance(robots, str) or len(robots) < 1
                or not all(isinstance(r, str) and r for r in robots)):
            raise ValueError(f'{where}.robots: expected a non-empty list of robot ids')
        if len(set(robots)) != len(robots):
            raise ValueError(f'{where}.robots: duplicate robot ids in {list(robots)}')
        n = len(robots)

        def _vector(key: str, required: bool) -> Tuple[float, ...]:
            value = spec.get(key)
            if value is None:
                if required:
                    raise ValueError(f'{where}.{key}: missing (list of {n} numbers, m)')
                return tuple(0.0 for _ in range(n))
            if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
                raise ValueError(f'{where}.{key}: expected a list of {n} numbers, got {value!r}')
            if len(value) != n:
                raise ValueError(f'{where}.{key}: expected {n} values (one per robot), '
                                 f'got {len(value)}')
            try:
                out = tuple(float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f'{where}.{key}: non-numeric entry in {value!r}') from None
            if not all(np.isfinite(out)):
                raise ValueError(f'{where}.{key}: non-finite entry in {value!r}')
            return out

        upwind = _vector('upwind_bias', True)
        crosswind = _vector('crosswind_bias', True)
        vertical = _vector('vertical_bias', False)
        raw_edges = spec.get('edges', [])
        if isinstance(raw_edges, (str, bytes)) or not isinstance(raw_edges, Sequence):
            raise ValueError(f'{where}.edges: expected a list of [robot, robot] pairs')
        edges = set()
        for k, edge in enumerate(raw_edges):
            if (isinstance(edge, (str, bytes)) or not isinstance(edge, Sequence)
                    or len(edge) != 2):
                raise ValueError(f'{where}.edges[{k}]: expected a [robot, robot] pair, '
                                 f'got {edge!r}')
            a, b = str(edge[0]), str(edge[1])
            for end in (a, b):
                if end not in robots:
                    raise ValueError(f'{where}.edges[{k}]: unknown robot {end!r}')
            if a == b:
                raise ValueError(f'{where}.edges[{k}]: self-loop on {a!r}')
            edges.add(tuple(sorted((a, b))))
        follower = str(spec.get('follower', '') or '')
        if follower and follower not in robots:
            raise ValueError(f'{where}.follower: {follower!r} is not one of the robots')
        return cls(name=str(spec.get('name', where)), robot_ids=tuple(robots),
                   upwind_bias=upwind, crosswind_bias=crosswind, vertical_bias=vertical,
                   edges=frozenset(edges), follower_id=follower)

    # ------------------------------------------------------------------ queries
    @property
    def is_3d(self) -> bool:
        """True when any robot has a non-zero vertical bias (Chapter 20)."""
        return any(abs(z) > CENTRE_TOLERANCE for z in self.vertical_bias)

    @functools.cached_property
    def _indices(self) -> Dict[str, int]:
        return {r: i for i, r in enumerate(self.robot_ids)}

    @functools.cached_property
    def _biases(self) -> Dict[str, np.ndarray]:
        return {r: np.array([self.upwind_bias[i], self.crosswind_bias[i],
                             self.vertical_bias[i]]) for i, r in enumerate(self.robot_ids)}

    @functools.cached_property
    def _neighbours(self) -> Dict[str, List[str]]:
        out = {}
        for rid in self.robot_ids:
            linked = {b if a == rid else a for a, b in self.edges if rid in (a, b)}
            out[rid] = [r for r in self.robot_ids if r in linked]
        return out

    def index(self, robot_id: str) -> int:
        """Position of ``robot_id`` in the formation; ValueError naming the id if absent."""
        try:
            return self._indices[robot_id]
        except KeyError:
            raise ValueError(f'robot_id {robot_id!r} is not in formation {self.name!r} '
                             f'({list(self.robot_ids)})') from None

    def bias(self, robot_id: str) -> np.ndarray:
        """Wind-frame bias (b_uw, b_cw, b_z) of one robot, m (a copy)."""
        self.index(robot_id)
        return self._biases[robot_id].copy()

    def neighbours(self, robot_id: str) -> List[str]:
        """Static-graph neighbours of ``robot_id``, in formation order."""
        self.index(robot_id)
        return list(self._neighbours[robot_id])

    def laplacian(self) -> np.ndarray:
        """Laplacian matrix (17.4) of the static graph: degree on the diagonal, -1 per edge."""
        n = len(self.robot_ids)
        lap = np.zeros((n, n))
        for a, b in self.edges:
            i, j = self.index(a), self.index(b)
            lap[i, j] = lap[j, i] = -1.0
            lap[i, i] += 1.0
            lap[j, j] += 1.0
        return lap

    def is_connected(self) -> bool:
        """True when the static graph connects every robot but the follower (17.3, 24.2)."""
        members = [r for r in self.robot_ids if r != self.follower_id]
        if not members:
            return False
        seen = {members[0]}
        stack = [members[0]]
        while stack:
            node = stack.pop()
            for nbr in self.neighbours(node):
                if nbr not in seen:
                    seen.add(nbr)
                    stack.append(nbr)
        return len(seen) == len(members)

    def _ground(self) -> List[int]:
        """Indices of the bottom-layer robots (all robots in 2D)."""
        lowest = min(self.vertical_bias)
        return [i for i, z in enumerate(self.vertical_bias) if z <= lowest + CENTRE_TOLERANCE]

    def classes(self) -> Dict[str, List[str]]:
        """Robot ids per odour class (cached); see :meth:`_classes`."""
        return self._class_table

    @functools.cached_property
    def _class_table(self) -> Dict[str, List[str]]:
        return self._classes()

    def _classes(self) -> Dict[str, List[str]]:
        """Robot ids per odour class: left, centre, right, front, back, top, bottom.

        Left / centre / right follow the sign of b_cw (17.1.1); in 3D only the bottom
        (ground) robots count there, since centring is decided by the ground robots alone
        (Chapter 20: with a single flying robot (20.5) balances c_l + c_r against the bottom
        centre robot). Front / back compare b_uw with the formation mean (19.2); top /
        bottom compare b_z with the lowest layer (20.6); ``top_centre`` holds the flying robots
        centred crosswind (used by the ``scale_centre_includes_flyer`` option of the tracer).
        """
        ids = self.robot_ids
        ground = self._ground() if self.is_3d else list(range(len(ids)))
        out: Dict[str, List[str]] = {k: [] for k in
                                     ('left', 'centre', 'right', 'front', 'back', 'top',
                                      'bottom', 'top_centre')}
        for i in ground:
            cw = self.crosswind_bias[i]
            key = ('left' if cw > CENTRE_TOLERANCE else
                   'right' if cw < -CENTRE_TOLERANCE else 'centre')
            out[key].append(ids[i])
        mean_uw = float(np.mean(self.upwind_bias))
        for i, uw in enumerate(self.upwind_bias):
            if uw > mean_uw + CENTRE_TOLERANCE:
                out['front'].append(ids[i])
            elif uw < mean_uw - CENTRE_TOLERANCE:
                out['back'].append(ids[i])
        if self.is_3d:
            ground_set = set(self._ground())
            for i in range(len(ids)):
                out['bottom' if i in ground_set else 'top'].append(ids[i])
                if i not in ground_set and abs(self.crosswind_bias[i]) <= CENTRE_TOLERANCE:
                    out['top_centre'].append(ids[i])
        return out

    def full_3d_classes(self) -> Dict[str, List[str]]:
        """Robot ids per class for full-3D centring (beyond the thesis; cached).

        ``left`` / ``centre`` / ``right`` by the sign of b_cw over every layer (not only the
        ground robots of :meth:`classes`), so flyers carry the crosswind information when the
        plume does not reach the ground; ``upper`` / ``lower``: b_z above / below the
        formation's mean b_z (its vertical centre, as front / back use the mean b_uw of 19.2),
        the c_t and c_b of the vertical centring urge
        (:func:`formation_control.core.behaviours.vertical_centring_urge`). Empty ``upper`` and
        ``lower`` in 2D.
        """
        return self._full_3d_table

    @functools.cached_property
    def _full_3d_table(self) -> Dict[str, List[str]]:
        out: Dict[str, List[str]] = {k: [] for k in ('left', 'centre', 'right', 'upper',
                                                     'lower')}
        mean_z = float(np.mean(self.vertical_bias))
        for i, rid in enumerate(self.robot_ids):
            cw = self.crosswind_bias[i]
            out['left' if cw > CENTRE_TOLERANCE else
                'right' if cw < -CENTRE_TOLERANCE else 'centre'].append(rid)
            z = self.vertical_bias[i]
            if z > mean_z + CENTRE_TOLERANCE:
                out['upper'].append(rid)
            elif z < mean_z - CENTRE_TOLERANCE:
                out['lower'].append(rid)
        return out

    # ------------------------------------------------------------------ derived formations
    # Beyond the thesis: the supervisor's finding arrangement when no finding formation file is
    # given, and the re-formed formation of the robots left after a robot loss.
    def diagonal(self) -> 'Formation':
        """Return the plume-finding diagonal (19.1) of this formation's robots, any number.

        The robots are ordered by crosswind bias (right to left; ties by upwind bias) and
        spread evenly on the diagonal ``b_uw = b_cw`` from -1 to 1, the span of the three
        robots of the thesis's diagonal (the spacing comes from (19.2)-(19.3)); consecutive
        robots are linked. Vertical biases are kept.
        """
        n = len(self.robot_ids)
        order = sorted(range(n), key=lambda i: (self.crosswind_bias[i], self.upwind_bias[i], i))
        place = {i: (-1.0 + 2.0 * k / (n - 1) if n > 1 else 0.0) for k, i in enumerate(order)}
        edges = frozenset(tuple(sorted((self.robot_ids[a], self.robot_ids[b])))
                          for a, b in zip(order, order[1:]))
        return Formation(name=f'{self.name}_diagonal', robot_ids=self.robot_ids,
                         upwind_bias=tuple(place[i] for i in range(n)),
                         crosswind_bias=tuple(place[i] for i in range(n)),
                         vertical_bias=self.vertical_bias, edges=edges,
                         follower_id=self.follower_id)

    def without(self, lost: Sequence[str], all_layers: bool = False) -> 'Formation':
        """Return the formation re-formed for the robots left when ``lost`` drop out.

        The lost robots and their edges are removed; the crosswind biases are re-centred on
        the middle of the remaining robots' crosswind extent, so the left / right classes of
        (17.9) stay balanced about the formation's centre (a line of three that loses its
        right robot becomes a line of two, one each side); upwind and vertical biases are
        kept. If no centre robot is left (b_cw = 0 on the ground layer) and three or more
        ground robots are, the one nearest the middle takes the centre slot (its crosswind
        bias becomes 0): the crosswind scaling of (17.7)/(17.14) needs a c_c. If the remaining
        static graph falls apart, it is repaired: the components are joined, one edge at a
        time, by the pair of robots closest in bias space.

        Parameters
        ----------
        lost : sequence of str
            Robots to remove (unknown ids are ignored).
        all_layers : bool
            Re-centre and refill the centre over every robot, not the lowest layer only (the
            full-3D formations, whose left / centre / right span every layer:
            :meth:`full_3d_classes`).

        Returns
        -------
        Formation
            ``self`` when nothing is removed.

        Raises
        ------
        ValueError
            When no robot would be left.
        """
        gone = set(lost) & set(self.robot_ids)
        if not gone:
            return self
        keep = [i for i, r in enumerate(self.robot_ids) if r not in gone]
        if not keep:
            raise ValueError(f'formation {self.name!r}: every robot lost')
        ids = tuple(self.robot_ids[i] for i in keep)
        ground = [i for i in keep if self.vertical_bias[i] <= min(
            self.vertical_bias[j] for j in keep) + CENTRE_TOLERANCE] \
            if self.is_3d and not all_layers else keep
        cws = [self.crosswind_bias[i] for i in ground]
        middle = 0.5 * (max(cws) + min(cws))
        crosswind = tuple(self.crosswind_bias[i] - middle for i in keep)
        crosswind = tuple(0.0 if abs(c) <= CENTRE_TOLERANCE else c for c in crosswind)
        centre = [k for k, i in enumerate(keep) if i in ground and crosswind[k] == 0.0]
        if not centre and len(ground) >= 3:
            # the centre robots are lost: the ground robot nearest the crosswind middle (then
            # nearest the lost centre's upwind bias, then by id) takes the centre slot, so the
            # scaling law (17.7)/(17.14) keeps a c_c to balance c_l + c_r against
            lost_centre = [i for i, r in enumerate(self.robot_ids) if r in gone and
                           abs(self.crosswind_bias[i] - middle) <= CENTRE_TOLERANCE]
            upwind = (float(np.mean([self.upwind_bias[i] for i in lost_centre]))
                      if lost_centre else 0.0)
            k = min((abs(crosswind[k]), abs(self.upwind_bias[i] - upwind), self.robot_ids[i], k)
                    for k, i in enumerate(keep) if i in ground)[3]
            crosswind = tuple(0.0 if j == k else c for j, c in enumerate(crosswind))
        edges = {e for e in self.edges if not (set(e) & gone)}
        bias = {self.robot_ids[i]: np.array([self.upwind_bias[i], crosswind[k],
                                             self.vertical_bias[i]])
                for k, i in enumerate(keep)}
        while True:
            component = _component(ids[0], edges)
            if len(component) == len(ids):
                break
            pairs = [(float(np.linalg.norm(bias[a] - bias[b])), a, b)
                     for a in ids if a in component for b in ids if b not in component]
            _, a, b = min(pairs)
            edges.add(tuple(sorted((a, b))))
        follower = self.follower_id if self.follower_id in ids else ''
        return Formation(name=f'{self.name}_without_{"_".join(sorted(gone))}',
                         robot_ids=ids, upwind_bias=tuple(self.upwind_bias[i] for i in keep),
                         crosswind_bias=crosswind,
                         vertical_bias=tuple(self.vertical_bias[i] for i in keep),
                         edges=frozenset(edges), follower_id=follower)


def _component(start: str, edges) -> set:
    """Robots reachable from ``start`` over ``edges``."""
    seen, stack = {start}, [start]
    while stack:
        node = stack.pop()
        for a, b in edges:
            for x, y in ((a, b), (b, a)):
                if x == node and y not in seen:
                    seen.add(y)
                    stack.append(y)
    return seen
