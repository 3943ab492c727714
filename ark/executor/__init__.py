"""The certified executor: the supervisor that plans, watches the reactive layer and replans; the robot seam;
the reactive loop; the wire protocol's server and client; and the end-to-end demo.

Modules: :mod:`~ark.executor.robot` (the ``Robot`` protocol), :mod:`~ark.executor.loop` (the reactive loop
over any robot), :mod:`~ark.executor.supervisor` (plans, deadlines, replans, concurrent replanning),
:mod:`~ark.executor.planning` (the planner as the supervisor sees it, blockages),
:mod:`ark.doors` (door geometry, crossings and door transit), :mod:`~ark.executor.events` (the JSON-lines log),
:mod:`~ark.executor.protocol` / :mod:`~ark.executor.server` / :mod:`~ark.executor.client` (the wire
protocol of ``spec/PROTOCOL.md``), :mod:`~ark.executor.simsession` and :mod:`~ark.executor.task` (the
simulated reactive layer and whole tasks, for the CLI) and :mod:`~ark.executor.demo`.
"""
