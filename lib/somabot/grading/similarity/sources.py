"""Where each question's answer may have been copied from (:data:`KNOWN_SOURCES`): the
library's own implementation, the standard library's ``graphlib``, networkx's
algorithms."""

from __future__ import annotations

#: Where each question's answer may have been copied from: modules (their whole source)
#: or ``module:function`` (one definition). Keyed by question id; the answer cell of a
#: question is the one its test cell checks (read from the solutions notebook).
KNOWN_SOURCES: dict[str, tuple[str, ...]] = {
    "robot.forward": ("somabot.robot.kinematics:forward", "somabot.robot.kinematics:_planar",
                      "somabot.robot.kinematics:tool_rotation"),
    "robot.inverse": ("somabot.robot.kinematics:inverse_all",
                      "somabot.robot.kinematics:inverse"),
    "rotation.code_rotation": ("somabot.rotation.gripper:manipulation",
                               "somabot.rotation.gripper:_pitch",
                               "somabot.rotation.gripper:code_rotation"),
    "rotation.table1": ("somabot.rotation.table1:_table", "somabot.rotation.table1:apply",
                        "somabot.rotation.gripper:_one_step_rotations"),
    "rotation.shortest_routes": (
        "somabot.rotation.routes:distances", "somabot.rotation.routes:_all_shortest_paths",
        "somabot.rotation.routes:_routes",
        "networkx.algorithms.shortest_paths.generic:all_shortest_paths",
        "networkx.algorithms.shortest_paths.unweighted:predecessor",
        "networkx.algorithms.shortest_paths.unweighted:single_source_shortest_path",
        "networkx.algorithms.shortest_paths.unweighted:bidirectional_shortest_path"),
    "rotation.route_cost": ("somabot.rotation.routes:CostModel",),
    "rotation.best_route": ("somabot.rotation.routes:best_route",
                            "somabot.rotation.routes:_routes", "somabot.rotation.routes:CostModel",
                            "networkx.algorithms.shortest_paths.generic:all_shortest_paths"),
    "assembly.place": ("somabot.assembly.pieces:transform",),
    "assembly.placement_counts": ("somabot.assembly.pieces:placements",
                                  "somabot.assembly.pieces:orientations",
                                  "somabot.assembly.pieces:normalize"),
    "assembly.on_top_of": ("somabot.assembly.order:on_top_of_graph",),
    "assembly.sequence": ("somabot.assembly.order:terminal_vertex_sequence",
                          "somabot.assembly.order:_lowest_first", "graphlib",
                          "networkx.algorithms.dag:topological_sort",
                          "networkx.algorithms.dag:topological_generations",
                          "networkx.algorithms.dag:lexicographical_topological_sort"),
    "assembly.cycle": ("somabot.assembly.order:find_cycle_by_walk",
                       "somabot.assembly.order:terminal_vertex_sequence", "graphlib",
                       "networkx.algorithms.cycles:find_cycle",
                       "networkx.algorithms.cycles:simple_cycles",
                       "networkx.algorithms.dag:topological_generations"),
    "assembly.labels": ("somabot.assembly.grasp:projections",
                        "somabot.assembly.grasp:scan_grasp"),
    "assembly.runs": ("somabot.assembly.grasp:_runs", "somabot.assembly.grasp:candidate_runs",
                      "somabot.assembly.grasp:has_grasp"),
}

