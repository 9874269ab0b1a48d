"""Rules between the parts of a results file that no dataset's layout states (the C++ reader's
host/io/record_consistency.cpp, same order, same messages): every count against the samples it
counts, and a checkpoint the sampler can start from. Not ported: the replica table and settings
against the stored config, which needs memtube's config parser (docs/python.md)."""

import math

import numpy as np

from .errors import ResultsError, require


def check_replica_order(replicas: dict, point_count: int, windows_per_ladder: int, staged: bool) -> None:
    """The row order of the replica table (point, replica, window; id = row)."""
    R = len(replicas["point"])
    W = max(1, windows_per_ladder)
    require(point_count >= 1 and R % (point_count * W) == 0, "replicas",
            f"{R} rows are not {point_count} points x replicas x {W} windows")
    per_point = R // point_count
    for r in range(R):
        row = f"row {r}"
        require(int(replicas["replica_id"][r]) == r, "replicas/replica_id",
                f"{row} holds id {int(replicas['replica_id'][r])}, expected {r}")
        require(int(replicas["point"][r]) == r // per_point, "replicas/point",
                f"{row} holds point {int(replicas['point'][r])}, expected {r // per_point}")
        require(int(replicas["replica_in_point"][r]) == (r % per_point) // W, "replicas/replica_in_point",
                f"{row} holds replica {int(replicas['replica_in_point'][r])}, expected {(r % per_point) // W}")
        if staged:
            require(int(replicas["ladder"][r]) == r // W and int(replicas["window"][r]) == r % W,
                    "replicas/ladder, window", f"{row} is not window {r % W} of ladder {r // W}")


def check_counts(h5, production: np.ndarray, windows: np.ndarray) -> None:
    """production: the assembled /series/production; windows: /replicas/window (-1 without staged
    insertion)."""
    N = h5["checkpoint/positions"].shape[1]
    samples = int(np.count_nonzero(production))
    counts, outside = h5["curvature_histogram/counts"][()], h5["curvature_histogram/outside"][()]
    R = counts.shape[0]
    for r in range(R):
        parts = [int(x) for x in outside[r]] + [int(x) for x in counts[r]]
        for part in parts:
            require(part <= samples * N, "curvature_histogram/counts",
                    f"replica {r}: a bin holds {part} vertices, more than {samples} production samples of {N}")
        binned = sum(parts)
        require(binned == samples * N, "curvature_histogram/counts",
                f"replica {r} bins {binned} vertices, {samples} production samples of {N} give {samples * N}")
    if float(h5["spectrum"].attrs["q_max"].reshape(-1)[0]) > 0:
        for r, frames in enumerate(h5["spectrum/frames"][()]):
            require(int(frames) == samples, "spectrum/frames",
                    f"replica {r} has {int(frames)} frames, {samples} production samples")
    g = h5["widom"]
    K = int(g.attrs["insertions_per_sample"].reshape(-1)[0])
    widom_samples = int(g.attrs["samples"].reshape(-1)[0])
    block_samples = int(g.attrs["block_samples"].reshape(-1)[0])
    blocks = widom_samples // block_samples if block_samples > 0 else 0
    require(widom_samples <= int(h5.attrs["total_steps"].reshape(-1)[0]), "widom", "more samples than steps")
    total = g["accumulators/insertions"][()]
    block_insertions = g["blocks/insertions"][()]
    block_count = block_insertions.shape[0] if block_insertions.ndim == 3 else 0
    current = g["current_block/insertions"][()]
    arrays = {group: [g[f"{group}/{n}"][()] for n in ("log_weight_max", "scaled_weight_sum",
                                                      "log_squared_weight_max", "scaled_squared_weight_sum",
                                                      "insertions")]
              for group in ("accumulators", "current_block", "blocks")}
    for r in range(R):
        _check_log_sum_exp([a[r] for a in arrays["accumulators"]], "widom/accumulators", r)
        _check_log_sum_exp([a[r] for a in arrays["current_block"]], "widom/current_block", r)
        for b in range(block_count):
            _check_log_sum_exp([a[b, r] for a in arrays["blocks"]], "widom/blocks", r)
        current_r = [a[r] for a in arrays["current_block"]]
        blocks_r = [[a[b, r] for a in arrays["blocks"]] for b in range(block_count)]
        total_r = [a[r] for a in arrays["accumulators"]]
        adds_up = True
        for k in range(3):
            combined = _combined([_slot(current_r, k)] + [_slot(p, k) for p in blocks_r])
            stored = _slot(total_r, k)
            adds_up = adds_up and _same_sum(combined[0], stored[0]) and _same_sum(combined[1], stored[1])
        require(adds_up, "widom/blocks", f"replica {r}: the blocks do not add up to the accumulators")
        expected = widom_samples * K if windows[r] <= 0 else 0
        replica = f"replica {r}"
        overall = int(total[r, 0])
        require(overall == expected, "widom/accumulators/insertions",
                f"{replica}: {overall} insertions, {widom_samples} samples of {K} give {expected}")
        parts = [int(total[r, 1]), int(total[r, 2]), int(current[r, 0])] + [int(x) for x in total[r, 3:]]
        if block_count:
            parts += [int(x) for x in block_insertions[:, r, 0]]
        for part in parts:
            require(part <= expected, "widom/accumulators/insertions",
                    f"{replica}: a count of {part} insertions, more than the {expected} it is part of")
        require(int(total[r, 1]) + int(total[r, 2]) == overall, "widom/accumulators/insertions",
                f"{replica}: the planar and tubular counts do not add up")
        require(sum(int(x) for x in total[r, 3:]) <= overall, "widom/accumulators/insertions",
                f"{replica}: more binned insertions than insertions")
        require(block_count == blocks, "widom/blocks",
                f"{replica}: {block_count} blocks, {widom_samples} samples of {block_samples} per block give {blocks}")
        in_blocks = int(current[r, 0]) + (sum(int(x) for x in block_insertions[:, r, 0]) if block_count else 0)
        require(in_blocks == overall, "widom/blocks",
                f"{replica}: the blocks hold other insertions than the accumulators")
    c = h5["checkpoint"]
    step = int(c.attrs["step"].reshape(-1)[0])
    P = c["protein_vertex"].shape[1]
    names = c["move_counter_names"][()].decode().split("\n")
    names = [n for n in names if n]
    move, window, sample = c["move_counts"][()], c["window_counts"][()], c["sample_counts"][()]
    for k, name in enumerate(names):
        attempts = None
        if len(name) > len("_accepts") and name.endswith("_accepts"):
            for j, other in enumerate(names):
                if other == name[: -len("_accepts")] + "_attempts":
                    attempts = j
        for r in range(R):
            now = int(move[r, k])
            require(now <= step * (3 * N + P + 100), "checkpoint/move_counts",
                    f"replica {r}: {now} {name} in {step} steps")
            require(attempts is None or now <= int(move[r, attempts]), "checkpoint/move_counts",
                    f"replica {r}: more {name} than attempts")
            require(int(window[r, k]) <= now and int(sample[r, k]) <= now, "checkpoint/window_counts",
                    f"replica {r}: {name} above the current count")
    if "staged" in h5 and "exchange_accepts" in h5["staged"]:
        accepts, attempts = h5["staged/exchange_accepts"][()].reshape(-1), h5["staged/exchange_attempts"][()].reshape(-1)
        interval = int(h5["staged"].attrs["exchange_interval"].reshape(-1)[0])
        events = step // interval + 1 if interval > 0 else 0
        for a, t in zip(accepts.tolist(), attempts.tolist()):
            require(t <= events, "staged/exchange_attempts", f"{t} attempts, more than the {events} exchange events")
            require(a <= t, "staged/exchange_accepts", "more accepts than attempts")
        round_trips = h5["staged/round_trips"][()]
        for trips in round_trips.reshape(-1).tolist():
            require(trips <= events, "staged/round_trips",
                    f"{trips} round trips, more than the {events} exchange events")
        K = round_trips.shape[1] if round_trips.ndim == 2 else 0
        accepted = h5["staged/exchange_accepts"][()]
        for l in range(round_trips.shape[0] if K > 1 else 0):
            trips, swaps = int(round_trips[l].sum()), int(accepted[l].sum())
            require(trips * (K - 1) <= 2 * swaps, "staged/round_trips",
                    f"ladder {l}: {trips} round trips from {swaps} accepted swaps")


def check_tubular_fraction(tubular_fraction: np.ndarray, vertices: int) -> None:
    """The tubular share of a staged sample counts vertices: a multiple of 1/N."""
    counts = np.asarray(tubular_fraction, dtype=np.float64).reshape(-1) * vertices
    bad = np.abs(counts - np.round(counts)) > 1e-6
    if bad.any():
        j = int(np.argmax(bad))
        require(False, "staged/tubular_fraction",
                f"index {j}: {'%f' % tubular_fraction.reshape(-1)[j]} is no share of {vertices} vertices")


def check_ladder_windows(staged_window: np.ndarray, members: np.ndarray) -> None:
    """At every staged sample the members of a ladder hold its K windows, one each.
    staged_window: (S, R) assembled; members: (L, K)."""
    L, K = members.shape
    for i in range(staged_window.shape[0]):
        for l in range(L):
            held = set()
            for k in range(K):
                w = int(staged_window[i, members[l, k]])
                require(w not in held, "staged/window", f"sample {i}: two replicas of ladder {l} in window {w}")
                held.add(w)


def check_exchange_crossings(staged_window: np.ndarray, staged_step: np.ndarray, checkpoint_step: int,
                             equilibration_steps: int, members: np.ndarray, accepts: np.ndarray,
                             replica_of_window: np.ndarray) -> None:
    """Each accepted swap across the boundary of windows k and k + 1 moves one replica up across
    it: a member below at one production sample and above at the next crossed it at least once,
    so the crossings up to the checkpoint bound exchange_accepts (L, K - 1) from below. A sample
    at the checkpoint step holds the checkpoint's ladder state (replica_of_window inverted)."""
    L, K = members.shape
    for i in np.flatnonzero(staged_step == checkpoint_step):
        for l in range(L):
            for k in range(K):
                r = int(replica_of_window[l, k])
                require(int(staged_window[i, r]) == k, "staged/replica_of_window",
                        f"ladder {l}, window {k}: replica {r}, but the sample at the checkpoint step puts it "
                        f"in window {int(staged_window[i, r])}")
    first = int(np.searchsorted(staged_step, equilibration_steps, side="right"))
    rows = int(np.searchsorted(staged_step, checkpoint_step, side="right"))
    w = staged_window[first:rows] if rows > first else staged_window[:0]
    for l in range(L if K > 1 else 0):
        ladder = w[:, members[l]]  # (S, K): each member's window per sample
        for k in range(K - 1):
            crossings = int(np.sum((ladder[:-1] <= k) & (ladder[1:] > k)))
            require(crossings <= int(accepts[l, k]), "staged/exchange_accepts",
                    f"ladder {l}, windows {k}-{k + 1}: {int(accepts[l, k])} accepted swaps, but the samples "
                    f"show {crossings} crossings")


def _merge(m1, s1, m2, s2):
    """log-sum-exp (max, scaled sum) of two sums combined, as memtube's LogSumExp::merge."""
    if math.isinf(m1) and m1 < 0:
        return m2, s2
    if math.isinf(m2) and m2 < 0:
        return m1, s1
    m = max(m1, m2)
    return m, s1 * math.exp(m1 - m) + s2 * math.exp(m2 - m)


def _same_sum(a, b) -> bool:
    (ma, sa), (mb, sb) = a, b
    if math.isinf(ma) or math.isinf(mb):
        return ma == mb and sa == sb
    return ma == mb and abs(sa - sb) <= 1e-8 * max(sa, sb)


def _slot(parts, k):
    """((max, sum), (squared max, squared sum)) of slot k."""
    log_max, scaled, log_max2, scaled2 = (np.asarray(p).reshape(-1) for p in parts[:4])
    return (float(log_max[k]), float(scaled[k])), (float(log_max2[k]), float(scaled2[k]))


def _combined(slots):
    w, w2 = (-math.inf, 0.0), (-math.inf, 0.0)
    for a, a2 in slots:
        w, w2 = _merge(*w, *a), _merge(*w2, *a2)
    return w, w2


def _check_log_sum_exp(parts, dataset: str, replica: int) -> None:
    """The C++ reader's check_log_sum_exp on one accumulator's slots (arrays over the slots)."""
    log_max, scaled, log_max2, scaled2, insertions = (np.asarray(p).reshape(-1) for p in parts)
    for k in range(len(log_max)):
        m, s, m2, s2, n = float(log_max[k]), float(scaled[k]), float(log_max2[k]), float(scaled2[k]), int(insertions[k])
        if math.isinf(m):
            ok = s == 0 and math.isinf(m2) and s2 == 0
        else:
            ok = (n > 0 and m2 == 2 * m and 1 <= s <= n * (1 + 1e-9) and 1 <= s2 <= n * (1 + 1e-9)
                  and s2 <= s * (1 + 1e-9) and s * s <= n * s2 * (1 + 1e-9))
        require(ok, dataset, f"replica {replica}, slot {k}: not the log-sum-exp state of its insertions")
    both = _combined([_slot(parts, 1), _slot(parts, 2)])
    overall = _slot(parts, 0)
    require(_same_sum(overall[0], both[0]) and _same_sum(overall[1], both[1]), dataset,
            f"replica {replica}: the overall slot is not the planar and tubular ones combined")


def _position(ring, vertex):
    return ring.index(vertex) if vertex in ring else -1


def topology_problem(rings, positions, box, min_sq=1.0, max_sq=3.0, max_degree=10):
    """The first problem memtube's validate_topology reports for a periodic membrane (None: valid)."""
    n = len(rings)
    for v in range(n):
        ring = rings[v]
        if len(ring) < 3 or len(ring) > max_degree:
            return f"vertex {v} has degree {len(ring)} outside [3, {max_degree}]"
        seen = set()
        for u in ring:
            if u < 0 or u >= n or u == v:
                return f"vertex {v} has an invalid neighbour {u}"
            if u in seen:
                return f"vertex {v} lists neighbour {u} twice"
            seen.add(u)
    for v in range(n):
        ring = rings[v]
        for k in range(len(ring)):
            a, b = ring[k], ring[(k + 1) % len(ring)]
            if _position(rings[a], v) < 0:
                return f"edge {v}-{a} is not in the ring of {a}"
            at_b = _position(rings[a], b)
            if at_b < 0 or rings[a][(at_b + 1) % len(rings[a])] != v:
                return f"triangle ({v}, {a}, {b}) is missing or reversed in the ring of {a}"
    degree_sum = sum(len(r) for r in rings)
    triangles = set()
    for v in range(n):
        ring = rings[v]
        for k in range(len(ring)):
            triangles.add(tuple(sorted((v, ring[k], ring[(k + 1) % len(ring)]))))
    edges, faces = degree_sum // 2, len(triangles)
    if degree_sum % 2 != 0:
        return "odd degree sum: adjacency is not symmetric"
    if 3 * faces != degree_sum:
        return f"3F = {3 * faces} != sum of degrees {degree_sum}: some edge does not border exactly two triangles"
    if n - edges + faces != 0:
        return f"V - E + F = {n - edges + faces}, expected 0"
    for v in range(n):
        for u in rings[v]:
            if u < v:
                continue
            d = positions[u] - positions[v]
            for axis in range(2):
                d[axis] -= box[axis] * math.floor(d[axis] / box[axis] + 0.5)
            length_sq = float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            if not (min_sq < length_sq < max_sq):
                return f"tether {v}-{u} has l^2 = {length_sq:g} outside ({min_sq:g}, {max_sq:g})"
    return None


def check_checkpoint_state(h5, n_p: np.ndarray, box_x: np.ndarray, box_y: np.ndarray, staged: bool) -> None:
    c = h5["checkpoint"]
    positions, neighbors = c["positions"][()], c["neighbors"][()]
    protein_vertex, protein_count = c["protein_vertex"][()], c["protein_count"][()]
    R, N = positions.shape[0], positions.shape[1]
    # The box the chain holds now (format 4; it moves at constant frame tension).
    box = c["box"][()] if "box" in c else np.stack([box_x, box_y], axis=1)
    for r in range(R):
        replica = f"replica {r}"
        rings = []
        for v in range(N):
            row = neighbors[r, v].tolist()
            padded = False
            for u in row:
                require(not (padded and u >= 0), "checkpoint/neighbors",
                        f"{replica}: vertex {v}: a neighbour after the -1 padding")
                padded = padded or u < 0
            rings.append([u for u in row if u >= 0])
        problem = topology_problem(rings, positions[r].astype(np.float64), (float(box[r, 0]), float(box[r, 1])))
        require(problem is None, "checkpoint/positions, neighbors", f"{replica}: not a valid membrane ({problem})")
        fields = int(n_p[r]) + (1 if staged else 0)
        require(int(protein_count[r]) == fields, "checkpoint/protein_count",
                f"{replica}: {int(protein_count[r])} fields, its row gives {fields}")
        hosts = set()
        for k, v in enumerate(protein_vertex[r].tolist()):
            counted = k < int(protein_count[r])
            require(v >= 0 if counted else v == -1, "checkpoint/protein_vertex",
                    f"{replica}: slot {k}" + (" has no vertex" if counted else " is not padding"))
            if counted:
                require(v not in hosts, "checkpoint/protein_vertex", f"{replica}: two fields on vertex {v}")
                hosts.add(v)


def check_snapshot_state(h5, name: str) -> None:
    """A snapshot's meshes and fields, as the C++ snapshot reader checks them."""
    where = f"damaged results file: snapshot {name}: "
    positions, neighbors = h5["positions"][()], h5["neighbors"][()]
    box, proteins = h5["box_length"][()], h5["protein_vertex"][()]
    R, N = positions.shape[0], positions.shape[1]
    for r in range(R):
        rings = []
        for v in range(N):
            ring = []
            for k, u in enumerate(neighbors[r, v].tolist()):
                if u >= 0 and len(ring) < k:
                    raise ResultsError(f"{where}replica {r}: vertex {v}: a neighbour after the -1 padding")
                if u >= 0:
                    ring.append(u)
            rings.append(ring)
        problem = topology_problem(rings, positions[r].astype(np.float64), (float(box[r, 0]), float(box[r, 1])))
        if problem is not None:
            raise ResultsError(f"{where}replica {r}: not a valid membrane ({problem})")
        row = proteins[r].tolist()
        sites = []
        for v in row:
            if v < 0:
                break
            sites.append(v)
        if any(v >= 0 for v in row[len(sites):]):
            raise ResultsError(f"{where}replica {r}: a field after the -1 padding")
        if len(set(sites)) != len(sites):
            raise ResultsError(f"{where}replica {r}: two fields on one vertex")
