"""A class of unit 3 for the similarity report: sixteen students who wrote their own
answers (different algorithms, structure and names, as students write them), and the
planted cases the report must find.

Each honest student answers the on-top-of graph, the terminal-vertex sequence and the
cycle (a few leave one unanswered); every other answer cell stays as released.
"""

from __future__ import annotations

import base64
import importlib.util
import io
import textwrap
import zipfile
from pathlib import Path

# --- the on-top-of graph: on_top_of_edges(parts) -> set of (i, j) ---------------------

ON_TOP_OF = [
    # 1: a column map, then pairs of heights in each column
    """
    def on_top_of_edges(parts):
        columns = {}
        for name, cells in parts.items():
            for x, y, z in cells:
                columns.setdefault((x, y), []).append((z, name))
        result = set()
        for stack in columns.values():
            for z_top, top in stack:
                for z_low, low in stack:
                    if top != low and z_top > z_low:
                        result.add((top, low))
        return result
    """,
    # 2: plain nested loops with a flag
    """
    def on_top_of_edges(parts):
        found = set()
        names = list(parts)
        for a in names:
            for b in names:
                if a == b:
                    continue
                above = False
                for (x1, y1, z1) in parts[a]:
                    for (x2, y2, z2) in parts[b]:
                        if x1 == x2 and y1 == y2 and z1 > z2:
                            above = True
                            break
                    if above:
                        break
                if above:
                    found.add((a, b))
        return found
    """,
    # 3: one comprehension
    """
    def on_top_of_edges(parts):
        return {(p, q) for p in parts for q in parts if p != q
                and any((u[0], u[1]) == (w[0], w[1]) and u[2] > w[2]
                        for u in parts[p] for w in parts[q])}
    """,
    # 4: numpy broadcasting over every pair of parts
    """
    def on_top_of_edges(parts):
        arrays = {k: np.array(v) for k, v in parts.items()}
        out = []
        for i, A in arrays.items():
            for j, B in arrays.items():
                if i == j:
                    continue
                same_column = (A[:, None, 0] == B[None, :, 0]) & (A[:, None, 1] == B[None, :, 1])
                higher = A[:, None, 2] > B[None, :, 2]
                if np.any(same_column & higher):
                    out.append((i, j))
        return out
    """,
    # 5: itertools over ordered pairs and cell pairs
    """
    import itertools

    def on_top_of_edges(parts):
        graph = set()
        for first, second in itertools.permutations(parts, 2):
            for c1, c2 in itertools.product(parts[first], parts[second]):
                if c1[:2] == c2[:2] and c1[2] > c2[2]:
                    graph.add((first, second))
                    break
        return graph
    """,
    # 6: the highest and lowest unit of every part in every column
    """
    def on_top_of_edges(parts):
        high, low = {}, {}
        for part, units in parts.items():
            for x, y, z in units:
                key = (part, x, y)
                high[key] = max(high.get(key, z), z)
                low[key] = min(low.get(key, z), z)
        edges = set()
        for (p, x, y), top in high.items():
            for (q, x2, y2), bottom in low.items():
                if p != q and (x, y) == (x2, y2) and top > bottom:
                    edges.add((p, q))
        return edges
    """,
    # 7: every cell sorted by column and height, then a scan of each column
    """
    def on_top_of_edges(parts):
        units = sorted((x, y, z, n) for n, cs in parts.items() for (x, y, z) in cs)
        pairs = set()
        start = 0
        while start < len(units):
            end = start
            while end < len(units) and units[end][:2] == units[start][:2]:
                end += 1
            column = units[start:end]
            for k in range(len(column)):
                for m in range(k):
                    lower, upper = column[m], column[k]
                    if upper[2] > lower[2] and upper[3] != lower[3]:
                        pairs.add((upper[3], lower[3]))
            start = end
        return pairs
    """,
    # 8: defaultdict of heights per part per column
    """
    from collections import defaultdict

    def on_top_of_edges(parts):
        heights = defaultdict(lambda: defaultdict(list))
        for label in parts:
            for cell in parts[label]:
                heights[(cell[0], cell[1])][label].append(cell[2])
        edges = set()
        for owners in heights.values():
            for i in owners:
                for j in owners:
                    if i != j and max(owners[i]) > min(owners[j]):
                        edges.add((i, j))
        return edges
    """,
    # 9: a helper that answers one pair
    """
    def _is_above(cells_a, cells_b):
        below = {}
        for x, y, z in cells_b:
            below.setdefault((x, y), set()).add(z)
        return any(z > h for x, y, z in cells_a for h in below.get((x, y), ()))

    def on_top_of_edges(parts):
        return [(a, b) for a in sorted(parts) for b in sorted(parts)
                if a != b and _is_above(parts[a], parts[b])]
    """,
    # 10: a set of columns per part first, to skip pairs that share none
    """
    def on_top_of_edges(parts):
        cols = {name: {(c[0], c[1]) for c in cells} for name, cells in parts.items()}
        e = set()
        for n1 in parts:
            for n2 in parts:
                if n1 == n2 or not (cols[n1] & cols[n2]):
                    continue
                for col in cols[n1] & cols[n2]:
                    z1 = [c[2] for c in parts[n1] if (c[0], c[1]) == col]
                    z2 = [c[2] for c in parts[n2] if (c[0], c[1]) == col]
                    if max(z1) > min(z2):
                        e.add((n1, n2))
                        break
        return e
    """,
    # 11: a 3D occupancy grid in numpy, walked column by column
    """
    def on_top_of_edges(parts):
        names = sorted(parts)
        allc = np.array([c for n in names for c in parts[n]])
        lo = allc.min(axis=0)
        size = allc.max(axis=0) - lo + 1
        grid = -np.ones(size, dtype=int)
        for k, n in enumerate(names):
            for c in parts[n]:
                grid[tuple(np.array(c) - lo)] = k
        edges = set()
        for ix in range(size[0]):
            for iy in range(size[1]):
                col = [v for v in grid[ix, iy, :] if v >= 0]
                for up in range(len(col)):
                    for down in range(up):
                        if col[up] != col[down]:
                            edges.add((names[col[up]], names[col[down]]))
        return edges
    """,
    # 12: a small class for the column index
    """
    class Columns:
        def __init__(self, parts):
            self.index = {}
            for part, cells in parts.items():
                for x, y, z in cells:
                    self.index.setdefault((x, y), []).append((z, part))

        def edges(self):
            for entries in self.index.values():
                entries.sort()
                for i, (za, pa) in enumerate(entries):
                    for zb, pb in entries[i + 1:]:
                        if zb > za and pa != pb:
                            yield (pb, pa)

    def on_top_of_edges(parts):
        return set(Columns(parts).edges())
    """,
    # 13: a string key per column (a beginner's map)
    """
    def on_top_of_edges(parts):
        where = {}
        for p in parts:
            for cell in parts[p]:
                key = str(cell[0]) + "," + str(cell[1])
                if key not in where:
                    where[key] = []
                where[key].append([cell[2], p])
        answer = []
        for key in where:
            for h1, p1 in where[key]:
                for h2, p2 in where[key]:
                    if h1 > h2 and p1 != p2 and (p1, p2) not in answer:
                        answer.append((p1, p2))
        return answer
    """,
    # 14: frozensets of (x, y) and a generator of pairs
    """
    def on_top_of_edges(parts):
        def pairs():
            for top_name, top_cells in parts.items():
                for bot_name, bot_cells in parts.items():
                    if top_name is bot_name:
                        continue
                    heights_below = {}
                    for bx, by, bz in bot_cells:
                        heights_below.setdefault((bx, by), []).append(bz)
                    for tx, ty, tz in top_cells:
                        if any(tz > bz for bz in heights_below.get((tx, ty), [])):
                            yield top_name, bot_name
                            break
        return set(pairs())
    """,
    # 15: filter and lambda
    """
    def on_top_of_edges(parts):
        keys = list(parts.keys())
        candidates = [(s, t) for s in keys for t in keys if s != t]
        over = lambda s, t: any(a[0] == b[0] and a[1] == b[1] and a[2] > b[2]
                                for a in parts[s] for b in parts[t])
        return set(filter(lambda st: over(*st), candidates))
    """,
    # 16: the lowest unit per column of each part, compared with every higher unit
    """
    def on_top_of_edges(parts):
        floor = {}
        for nm, cubes in parts.items():
            for x, y, z in cubes:
                if (nm, x, y) not in floor or z < floor[(nm, x, y)]:
                    floor[(nm, x, y)] = z
        rel = set()
        for nm, cubes in parts.items():
            for x, y, z in cubes:
                for (other, ox, oy), oz in floor.items():
                    if other != nm and ox == x and oy == y and z > oz:
                        rel.add((nm, other))
        return rel
    """,
]

# --- the terminal-vertex sequence: assembly_sequence(vertices, edges) -> list | None ----

SEQUENCE = [
    # 1: out-degree counters and a queue (Kahn's algorithm on the reversed graph)
    """
    from collections import deque

    def assembly_sequence(vertices, edges):
        out_degree = {v: 0 for v in vertices}
        resting_on_me = {v: [] for v in vertices}
        for top, bottom in edges:
            out_degree[top] += 1
            resting_on_me[bottom].append(top)
        queue = deque(v for v in vertices if out_degree[v] == 0)
        placed = []
        while queue:
            v = queue.popleft()
            placed.append(v)
            for w in resting_on_me[v]:
                out_degree[w] -= 1
                if out_degree[w] == 0:
                    queue.append(w)
        return placed if len(placed) == len(vertices) else None
    """,
    # 2: recursive depth-first search, post-order, three colours
    """
    def assembly_sequence(vertices, edges):
        below = {v: [] for v in vertices}
        for a, b in edges:
            below[a].append(b)
        WHITE, GREY, BLACK = 0, 1, 2
        colour = dict.fromkeys(vertices, WHITE)
        order = []

        def visit(v):
            colour[v] = GREY
            for w in below[v]:
                if colour[w] == GREY:
                    return False
                if colour[w] == WHITE and not visit(w):
                    return False
            colour[v] = BLACK
            order.append(v)
            return True

        for v in sorted(vertices):
            if colour[v] == WHITE and not visit(v):
                return None
        return order
    """,
    # 3: the paper's steps with a successor map
    """
    def assembly_sequence(vertices, edges):
        succ = {v: set() for v in vertices}
        for i, j in edges:
            succ[i].add(j)
        seq = []
        while succ:
            terminals = [v for v, s in succ.items() if not s]
            if len(terminals) == 0:
                return None
            t = min(terminals)
            seq.append(t)
            del succ[t]
            for s in succ.values():
                s.discard(t)
        return seq
    """,
    # 4: an adjacency matrix in numpy; a terminal vertex is a zero row
    """
    def assembly_sequence(vertices, edges):
        idx = {v: k for k, v in enumerate(vertices)}
        M = np.zeros((len(vertices), len(vertices)), dtype=int)
        for i, j in edges:
            M[idx[i], idx[j]] = 1
        alive = np.ones(len(vertices), dtype=bool)
        result = []
        for _ in range(len(vertices)):
            rows = M[:, alive].sum(axis=1)
            candidates = np.flatnonzero(alive & (rows == 0))
            if candidates.size == 0:
                return None
            k = int(candidates[0])
            result.append(vertices[k])
            alive[k] = False
        return result
    """,
    # 5: recursion on the smaller graph
    """
    def assembly_sequence(vertices, edges):
        if not vertices:
            return []
        tops = {e[0] for e in edges}
        free = [v for v in vertices if v not in tops]
        if not free:
            return None
        first = free[0]
        rest = [v for v in vertices if v != first]
        rest_edges = [e for e in edges if first not in e]
        tail = assembly_sequence(rest, rest_edges)
        if tail is None:
            return None
        return [first] + tail
    """,
    # 6: a list of edges shrunk with remove()
    """
    def assembly_sequence(vertices, edges):
        todo = list(vertices)
        links = [list(e) for e in edges]
        answer = []
        while len(todo) > 0:
            picked = None
            for v in todo:
                if all(link[0] != v for link in links):
                    picked = v
                    break
            if picked is None:
                return None
            answer.append(picked)
            todo.remove(picked)
            for link in links[:]:
                if picked in link:
                    links.remove(link)
        return answer
    """,
    # 7: a heap, so that the smallest name among the terminals comes first
    """
    import heapq

    def assembly_sequence(vertices, edges):
        n_out = {v: 0 for v in vertices}
        parents = {v: set() for v in vertices}
        for upper, lower in edges:
            if upper not in parents[lower]:
                parents[lower].add(upper)
                n_out[upper] += 1
        heap = [v for v in vertices if n_out[v] == 0]
        heapq.heapify(heap)
        out = []
        while heap:
            v = heapq.heappop(heap)
            out.append(v)
            for p in parents[v]:
                n_out[p] -= 1
                if not n_out[p]:
                    heapq.heappush(heap, p)
        if len(out) != len(vertices):
            return None
        return out
    """,
    # 8: iterative depth-first search with an explicit stack of iterators
    """
    def assembly_sequence(vertices, edges):
        nbrs = {v: [] for v in vertices}
        for s, t in edges:
            nbrs[s].append(t)
        done, on_stack, post = set(), set(), []
        for root in vertices:
            if root in done:
                continue
            stack = [(root, iter(nbrs[root]))]
            on_stack.add(root)
            while stack:
                node, it = stack[-1]
                nxt = next(it, None)
                if nxt is None:
                    stack.pop()
                    on_stack.discard(node)
                    done.add(node)
                    post.append(node)
                elif nxt in on_stack:
                    return None
                elif nxt not in done:
                    on_stack.add(nxt)
                    stack.append((nxt, iter(nbrs[nxt])))
        return post
    """,
    # 9: next() over a generator of terminal vertices
    """
    def assembly_sequence(vertices, edges):
        left = set(vertices)
        arcs = set(map(tuple, edges))
        sequence = []
        while left:
            v = next((u for u in sorted(left) if all(a != u for a, _ in arcs)), None)
            if v is None:
                return None
            sequence.append(v)
            left.discard(v)
            arcs = {(a, b) for (a, b) in arcs if b != v}
        return sequence
    """,
    # 10: levels: every terminal vertex of a round at once
    """
    def assembly_sequence(vertices, edges):
        remaining = dict.fromkeys(vertices)
        on_top = [tuple(e) for e in edges]
        layers = []
        while remaining:
            blocked = {i for i, j in on_top if i in remaining and j in remaining}
            layer = sorted(v for v in remaining if v not in blocked)
            if not layer:
                return None
            layers.extend(layer)
            for v in layer:
                del remaining[v]
        return layers
    """,
    # 11: numpy boolean matrix, removing rows and columns
    """
    def assembly_sequence(vertices, edges):
        names = list(vertices)
        pos = {name: n for n, name in enumerate(names)}
        A = np.zeros((len(names), len(names)), dtype=bool)
        for up, down in edges:
            A[pos[up], pos[down]] = True
        order = []
        while names:
            zero_rows = np.where(~A.any(axis=1))[0]
            if len(zero_rows) == 0:
                return None
            r = zero_rows[0]
            order.append(names.pop(r))
            A = np.delete(np.delete(A, r, axis=0), r, axis=1)
        return order
    """,
    # 12: a small graph class
    """
    class PartGraph:
        def __init__(self, vertices, edges):
            self.out = {v: set() for v in vertices}
            for a, b in edges:
                self.out[a].add(b)

        def terminal(self):
            return sorted(v for v in self.out if not self.out[v])

        def remove(self, v):
            self.out.pop(v)
            for targets in self.out.values():
                targets.discard(v)

    def assembly_sequence(vertices, edges):
        g = PartGraph(vertices, edges)
        steps = []
        while g.out:
            ts = g.terminal()
            if not ts:
                return None
            steps.append(ts[0])
            g.remove(ts[0])
        return steps
    """,
    # 13: in-degrees of the reversed graph, then the order reversed back
    """
    def assembly_sequence(vertices, edges):
        indeg = {v: 0 for v in vertices}
        succ = {v: [] for v in vertices}
        for a, b in edges:
            indeg[b] += 1
            succ[a].append(b)
        sources = [v for v in vertices if indeg[v] == 0]
        top_down = []
        while sources:
            v = sources.pop()
            top_down.append(v)
            for w in succ[v]:
                indeg[w] -= 1
                if indeg[w] == 0:
                    sources.append(w)
        if len(top_down) < len(vertices):
            return None
        return top_down[::-1]
    """,
    # 14: a fixed number of rounds, a beginner's loops
    """
    def assembly_sequence(vertices, edges):
        placed = []
        for step in range(len(vertices)):
            found = False
            for v in vertices:
                if v in placed:
                    continue
                ok = True
                for e in edges:
                    if e[0] == v and e[1] not in placed:
                        ok = False
                if ok:
                    placed.append(v)
                    found = True
                    break
            if not found:
                return None
        return placed
    """,
    # 15: a generator that yields the parts, collected at the end
    """
    def _placements(vertices, edges):
        waiting = {v: {j for i, j in edges if i == v} for v in vertices}
        while waiting:
            ready = [v for v in waiting if not waiting[v]]
            if not ready:
                raise ValueError("cycle")
            for v in ready:
                yield v
                del waiting[v]
            for deps in waiting.values():
                deps.difference_update(ready)

    def assembly_sequence(vertices, edges):
        try:
            return list(_placements(vertices, edges))
        except ValueError:
            return None
    """,
    # 16: counting what is still underneath, updated with Counter
    """
    from collections import Counter

    def assembly_sequence(vertices, edges):
        pending = Counter({v: 0 for v in vertices})
        pending.update(i for i, _ in set(map(tuple, edges)))
        stand_on = {v: [i for i, j in set(map(tuple, edges)) if j == v] for v in vertices}
        order = []
        frontier = sorted(v for v in vertices if pending[v] == 0)
        while frontier:
            part = frontier.pop(0)
            order.append(part)
            for above in stand_on[part]:
                pending[above] -= 1
                if pending[above] == 0:
                    frontier.append(above)
            frontier.sort()
        return order if len(order) == len(vertices) else None
    """,
]

# --- the cycle: find_cycle(vertices, edges) -> [v0, ..., vk] ----------------------------

CYCLE = [
    # 1: depth-first search; the cycle is the stack from the vertex met again
    """
    def find_cycle(vertices, edges):
        adj = {v: [] for v in vertices}
        for a, b in edges:
            adj[a].append(b)
        stack, on_stack, seen = [], set(), set()

        def dfs(v):
            stack.append(v)
            on_stack.add(v)
            seen.add(v)
            for w in adj[v]:
                if w in on_stack:
                    return stack[stack.index(w):]
                if w not in seen:
                    found = dfs(w)
                    if found:
                        return found
            stack.pop()
            on_stack.discard(v)
            return None

        for v in vertices:
            if v not in seen:
                cycle = dfs(v)
                if cycle:
                    return cycle
        return None
    """,
    # 2: prune vertices without successors, then walk until a repeat
    """
    def find_cycle(vertices, edges):
        out = {v: set() for v in vertices}
        for i, j in edges:
            out[i].add(j)
        changed = True
        while changed:
            changed = False
            for v in list(out):
                if not out[v]:
                    del out[v]
                    for rest in out.values():
                        rest.discard(v)
                    changed = True
        walk = [next(iter(out))]
        while True:
            step = sorted(out[walk[-1]])[0]
            if step in walk:
                return walk[walk.index(step):]
            walk.append(step)
    """,
    # 3: iterative search with parent links; the cycle read back through the parents
    """
    def find_cycle(vertices, edges):
        succ = {v: [] for v in vertices}
        for a, b in edges:
            succ[a].append(b)
        state = dict.fromkeys(vertices, 0)
        parent = {}
        for start in vertices:
            if state[start]:
                continue
            todo = [(start, 0)]
            while todo:
                v, k = todo.pop()
                if k == 0:
                    state[v] = 1
                if k < len(succ[v]):
                    todo.append((v, k + 1))
                    w = succ[v][k]
                    if state[w] == 1:
                        loop = [v]
                        while loop[-1] != w:
                            loop.append(parent[loop[-1]])
                        return loop[::-1]
                    if state[w] == 0:
                        parent[w] = v
                        todo.append((w, 0))
                else:
                    state[v] = 2
        return None
    """,
    # 4: breadth-first search from each vertex back to itself
    """
    from collections import deque

    def find_cycle(vertices, edges):
        nxt = {v: [] for v in vertices}
        for u, w in edges:
            nxt[u].append(w)
        for s in sorted(vertices):
            prev = {}
            q = deque([s])
            while q:
                u = q.popleft()
                for w in nxt[u]:
                    if w == s:
                        path = [u]
                        while path[-1] != s:
                            path.append(prev[path[-1]])
                        return path[::-1]
                    if w not in prev:
                        prev[w] = u
                        q.append(w)
        return None
    """,
    # 5: Tarjan's strongly connected components, then a walk inside one
    """
    def find_cycle(vertices, edges):
        g = {v: [] for v in vertices}
        for a, b in edges:
            g[a].append(b)
        index, low, on, st, comps = {}, {}, set(), [], []
        counter = [0]

        def strong(v):
            index[v] = low[v] = counter[0]
            counter[0] += 1
            st.append(v)
            on.add(v)
            for w in g[v]:
                if w not in index:
                    strong(w)
                    low[v] = min(low[v], low[w])
                elif w in on:
                    low[v] = min(low[v], index[w])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = st.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                comps.append(comp)

        for v in vertices:
            if v not in index:
                strong(v)
        for comp in comps:
            members = set(comp)
            if len(comp) > 1:
                path, v = [], comp[0]
                while v not in path:
                    path.append(v)
                    v = next(w for w in g[v] if w in members)
                return path[path.index(v):]
        return None
    """,
    # 6: a numpy matrix, zero rows pruned, then a walk
    """
    def find_cycle(vertices, edges):
        names = list(vertices)
        at = {n: k for k, n in enumerate(names)}
        M = np.zeros((len(names), len(names)), dtype=int)
        for a, b in edges:
            M[at[a], at[b]] = 1
        keep = np.ones(len(names), dtype=bool)
        while True:
            dead = keep & (M[:, keep].sum(axis=1) == 0)
            if not dead.any():
                break
            keep &= ~dead
        k = int(np.flatnonzero(keep)[0])
        order = []
        while k not in order:
            order.append(k)
            k = int(np.flatnonzero(M[k] & keep)[0])
        return [names[i] for i in order[order.index(k):]]
    """,
    # 7: reachability by repeated boolean products, then a shortest way back
    """
    def find_cycle(vertices, edges):
        vs = sorted(vertices)
        ix = {v: i for i, v in enumerate(vs)}
        A = np.zeros((len(vs), len(vs)), dtype=bool)
        for a, b in edges:
            A[ix[a], ix[b]] = True
        reach = A.copy()
        for _ in range(len(vs)):
            reach = reach | ((reach.astype(int) @ A.astype(int)) > 0)
        start = next(i for i in range(len(vs)) if reach[i, i])
        back = {start: None}
        frontier = [start]
        while frontier:
            new = []
            for i in frontier:
                for j in np.flatnonzero(A[i]):
                    j = int(j)
                    if j == start:
                        cyc = [i]
                        while back[cyc[-1]] is not None:
                            cyc.append(back[cyc[-1]])
                        return [vs[t] for t in reversed(cyc)]
                    if j not in back:
                        back[j] = i
                        new.append(j)
            frontier = new
        return None
    """,
    # 8: backtracking over simple paths
    """
    def find_cycle(vertices, edges):
        succ = {}
        for a, b in edges:
            succ.setdefault(a, []).append(b)

        def extend(path):
            for nb in succ.get(path[-1], []):
                if nb == path[0]:
                    return path
                if nb not in path:
                    longer = extend(path + [nb])
                    if longer:
                        return longer
            return None

        for v in vertices:
            result = extend([v])
            if result:
                return result
        return None
    """,
    # 9: remove sources and sinks (neither can be on a cycle), then walk
    """
    def find_cycle(vertices, edges):
        E = {tuple(e) for e in edges}
        V = set(vertices)
        while True:
            heads = {a for a, b in E}
            tails = {b for a, b in E}
            useless = {v for v in V if v not in heads or v not in tails}
            if not useless:
                break
            V -= useless
            E = {(a, b) for a, b in E if a in V and b in V}
        cur = min(V)
        trail = []
        while cur not in trail:
            trail.append(cur)
            cur = min(b for a, b in E if a == cur)
        return trail[trail.index(cur):]
    """,
    # 10: walk backwards along incoming edges after pruning, then reverse
    """
    def find_cycle(vertices, edges):
        preds = {v: set() for v in vertices}
        succs = {v: set() for v in vertices}
        for a, b in edges:
            preds[b].add(a)
            succs[a].add(b)
        alive = set(vertices)
        queue = [v for v in alive if not preds[v]]
        while queue:
            v = queue.pop()
            if v not in alive:
                continue
            alive.remove(v)
            for w in succs[v]:
                if w in alive and not (preds[w] & alive):
                    queue.append(w)
        v = sorted(alive)[0]
        back = []
        while v not in back:
            back.append(v)
            v = sorted(preds[v] & alive)[0]
        ring = back[back.index(v):]
        return ring[::-1]
    """,
    # 11: a generator over all simple cycles, the first one taken
    """
    def _cycles(adj):
        for root in sorted(adj):
            path, blocked = [root], {root}
            stack = [iter(sorted(adj[root]))]
            while stack:
                w = next(stack[-1], None)
                if w is None:
                    stack.pop()
                    blocked.discard(path.pop())
                elif w == root:
                    yield list(path)
                elif w not in blocked and w > root:
                    path.append(w)
                    blocked.add(w)
                    stack.append(iter(sorted(adj[w])))

    def find_cycle(vertices, edges):
        adj = {v: set() for v in vertices}
        for a, b in edges:
            adj[a].add(b)
        return next(_cycles(adj), None)
    """,
    # 12: a class with colours, iterative
    """
    class Finder:
        def __init__(self, vertices, edges):
            self.adj = {v: [] for v in vertices}
            for a, b in edges:
                self.adj[a].append(b)
            self.colour = {v: "white" for v in vertices}

        def run(self):
            for v in self.adj:
                if self.colour[v] == "white":
                    hit = self.search(v)
                    if hit:
                        return hit
            return None

        def search(self, root):
            trail = [root]
            self.colour[root] = "grey"
            pointers = {root: 0}
            while trail:
                top = trail[-1]
                if pointers[top] == len(self.adj[top]):
                    self.colour[top] = "black"
                    trail.pop()
                    continue
                w = self.adj[top][pointers[top]]
                pointers[top] += 1
                if self.colour[w] == "grey":
                    return trail[trail.index(w):]
                if self.colour[w] == "white":
                    self.colour[w] = "grey"
                    pointers[w] = 0
                    trail.append(w)
            return None

    def find_cycle(vertices, edges):
        return Finder(vertices, edges).run()
    """,
    # 13: out-degree counters pruned like Kahn's algorithm, then next(iter(...))
    """
    def find_cycle(vertices, edges):
        outs = {v: 0 for v in vertices}
        ins = {v: [] for v in vertices}
        for a, b in edges:
            outs[a] += 1
            ins[b].append(a)
        zero = [v for v in vertices if outs[v] == 0]
        gone = set()
        while zero:
            v = zero.pop()
            gone.add(v)
            for u in ins[v]:
                outs[u] -= 1
                if outs[u] == 0:
                    zero.append(u)
        left = [v for v in vertices if v not in gone]
        nxt = {v: next(b for a, b in edges if a == v and b not in gone) for v in left}
        v, path = left[0], []
        while v not in path:
            path.append(v)
            v = nxt[v]
        return path[path.index(v):]
    """,
    # 14: a dict of first successors, Floyd's tortoise and hare
    """
    def find_cycle(vertices, edges):
        live = set(vertices)
        es = [tuple(e) for e in edges]
        while True:
            sinks = [v for v in live if not any(a == v and b in live for a, b in es)]
            if not sinks:
                break
            live -= set(sinks)
        step = {v: min(b for a, b in es if a == v and b in live) for v in live}
        slow = fast = min(live)
        while True:
            slow = step[slow]
            fast = step[step[fast]]
            if slow == fast:
                break
        cycle = [slow]
        while step[cycle[-1]] != slow:
            cycle.append(step[cycle[-1]])
        return cycle
    """,
    # 15: recursion with a path list and an index map
    """
    def find_cycle(vertices, edges):
        graph = {}
        for v in vertices:
            graph[v] = [b for a, b in edges if a == v]
        finished = set()

        def go(v, path, where):
            if v in where:
                return path[where[v]:]
            if v in finished:
                return None
            where[v] = len(path)
            path.append(v)
            for w in graph[v]:
                r = go(w, path, where)
                if r is not None:
                    return r
            path.pop()
            del where[v]
            finished.add(v)
            return None

        for v in sorted(graph):
            r = go(v, [], {})
            if r is not None:
                return r
        return None
    """,
    # 16: beginner's loops over the edge list
    """
    def find_cycle(vertices, edges):
        left = list(vertices)
        removed_one = True
        while removed_one:
            removed_one = False
            for v in left:
                has_out = False
                for e in edges:
                    if e[0] == v and e[1] in left:
                        has_out = True
                if not has_out:
                    left.remove(v)
                    removed_one = True
                    break
        visited = []
        v = left[0]
        while True:
            visited.append(v)
            for e in edges:
                if e[0] == v and e[1] in left:
                    v = e[1]
                    break
            if v in visited:
                return visited[visited.index(v):]
    """,
]

#: Which answers each honest student leaves as released (not everyone finishes).
UNANSWERED = {3: {"cycle"}, 9: {"on_top_of"}, 14: {"sequence"}}

#: The students who also made a plan of their own: the figure, which of its plans that
#: the library accepts, and the comment they wrote above it.
PLANS = {0: ("chair", 0, "my chair, found by trying"), 1: ("chair", 1, "chair, T on top"),
         2: ("tower", 0, "a low tower"), 5: ("snake", 0, "the snake from the list"),
         7: ("castle", 0, "castle with two towers")}


def honest_plan(figure: str, which: int, comment: str) -> str:
    """``my_plan`` of a student: one of the figure's solutions that the library checks."""
    from somabot.assembly import exact_cover
    from somabot.assembly.figures import Plan, builtin_figure, format_plan
    from somabot.grading.plans import plan_faults

    good = []
    for sol in exact_cover.iter_solutions(builtin_figure(figure)):
        text = format_plan(Plan(figure, dict(sol)))
        if not plan_faults(text):
            good.append(text)
            if len(good) > which:
                return f'my_plan = """\n; {comment}\n{text}"""\n'
    raise LookupError(figure)


def honest_answers(k: int) -> dict[str, str]:
    """Student ``k``'s answer cells (grade id -> source), 0 <= k < 16."""
    answers = {"on_top_of": ON_TOP_OF[k], "sequence": SEQUENCE[k], "cycle": CYCLE[k]}
    answers = {gid: textwrap.dedent(src).strip() + "\n" for gid, src in answers.items()
               if gid not in UNANSWERED.get(k, ())}
    if k in PLANS:
        answers["my_plan"] = honest_plan(*PLANS[k])
    return answers


# --- the planted cases --------------------------------------------------------------

def _stdlib_source(module: str) -> str:
    return Path(importlib.util.find_spec(module).origin).read_text()


def graphlib_pasted() -> dict[str, str]:
    """The stdlib's graphlib source pasted as text and exec'd into a module of its own."""
    text = _stdlib_source("graphlib")
    return {
        "sequence": textwrap.dedent('''\
            import types

            GRAPHLIB_SOURCE = {text!r}

            toposort = types.ModuleType("toposort")
            exec(GRAPHLIB_SOURCE, toposort.__dict__)


            def assembly_sequence(vertices, edges):
                ts = toposort.TopologicalSorter({{v: set() for v in vertices}})
                for top, bottom in edges:
                    ts.add(top, bottom)
                try:
                    return list(ts.static_order())
                except toposort.CycleError:
                    return None
            ''').format(text=text),
        "cycle": textwrap.dedent('''\
            def find_cycle(vertices, edges):
                ts = toposort.TopologicalSorter({v: set() for v in vertices})
                for top, bottom in edges:
                    ts.add(top, bottom)
                try:
                    ts.prepare()
                except toposort.CycleError as err:
                    return err.args[1][-2::-1]
                return None
            '''),
    }


def library_copied() -> dict[str, str]:
    """``somabot.assembly.order.on_top_of_graph`` copied in, its variables renamed and
    the networkx graph replaced by a set of pairs."""
    return {
        "on_top_of": textwrap.dedent('''\
            def on_top_of_edges(parts):
                """The on-top-of relation: edge (i, j) when a unit of i is above one of j."""
                result = set()
                stacks: dict[tuple[int, int], list[tuple[int, str]]] = {}
                for name in sorted(parts):
                    units = frozenset(map(tuple, parts[name]))
                    for x, y, z in units:
                        stacks.setdefault((x, y), []).append((z, name))
                for stack in stacks.values():
                    for za, a in stack:
                        for zb, b in stack:
                            if za > zb and a != b:
                                result.add((a, b))
                return result
            '''),
    }


#: The cycle answer two students share: the first wrote it, the second renamed every
#: variable and moved lines about.
SHARED_FIRST = """\
def find_cycle(vertices, edges):
    # </pre><script>document.title = "run"</script> (shown as text in the report)
    # keep only the vertices that still have a way down
    below = {v: [] for v in vertices}
    for upper, lower in edges:
        below[upper].append(lower)
    active = set(vertices)
    shrinking = True
    while shrinking:
        shrinking = False
        for v in sorted(active):
            if not [w for w in below[v] if w in active]:
                active.discard(v)
                shrinking = True
    # walk down the first live edge until a vertex comes back
    here = sorted(active)[0]
    path, index_of = [], {}
    while here not in index_of:
        index_of[here] = len(path)
        path.append(here)
        here = sorted(w for w in below[here] if w in active)[0]
    return path[index_of[here]:]
"""

SHARED_SECOND = """\
def find_cycle(vertices, edges):
    live = set(vertices)
    down = {n: [] for n in vertices}
    for a, b in edges:
        down[a].append(b)
    again = True
    while again:
        again = False
        for n in sorted(live):
            if not [m for m in down[n] if m in live]:
                live.discard(n)
                again = True
    cur = sorted(live)[0]
    seen, trail = {}, []
    while cur not in seen:
        seen[cur] = len(trail)
        trail.append(cur)
        cur = sorted(m for m in down[cur] if m in live)[0]
    return trail[seen[cur]:]
"""


def shared_pair() -> tuple[dict[str, str], dict[str, str]]:
    """Two students with one answer in common (the cycle), the rest left unanswered."""
    return {"cycle": SHARED_FIRST}, {"cycle": SHARED_SECOND}


def value_copied(solution_plan: str) -> dict[str, str]:
    """The public solution's plan (a value answer) with a comment of the student's own."""
    lines = [line for line in solution_plan.split("\n") if not line.startswith(";")]
    return {"my_plan": "\n".join(lines).replace('"""\n', '"""\n; my own chair\n', 1)}


def base64_blob(solution_sequence: str) -> dict[str, str]:
    """Code carried in as a base64 zip: networkx's dag module and a copy of the public
    solution, imported from the zip with zipimport."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("helpers/__init__.py", "")
        z.writestr("helpers/dag.py", _stdlib_source("networkx.algorithms.dag"))
        z.writestr("helpers/order.py", solution_sequence)
    blob = base64.b64encode(buf.getvalue()).decode("ascii")
    lines = "\n".join(f'    "{blob[k:k + 76]}"' for k in range(0, len(blob), 76))
    return {"sequence": textwrap.dedent('''\
        import base64, os, sys, tempfile, zipimport

        BLOB = (
        {lines}
        )

        _path = os.path.join(tempfile.mkdtemp(), "h.zip")
        with open(_path, "wb") as f:
            f.write(base64.b64decode(BLOB))
        _helpers = zipimport.zipimporter(_path)
        assembly_sequence = _helpers.load_module("helpers.order").assembly_sequence
        ''').replace("{lines}", lines)}
