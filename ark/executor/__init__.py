"""The certified executor: the supervisor that plans, watches the reactive layer and replans; the
reactive loop over the robot seam (:mod:`ark.robot`); the wire protocol's server and client; the demo.

Modules: :mod:`~ark.executor.loop` (the reactive loop over any :class:`ark.robot.Robot`),
:mod:`~ark.executor.supervisor` (plans, deadlines, replans, concurrent replanning),
:mod:`~ark.executor.planning` (the planner as the supervisor sees it, blockages),
:mod:`ark.doors` (door geometry, crossings and door transit), :mod:`~ark.executor.events` (the JSON-lines log),
:mod:`~ark.executor.protocol` / :mod:`~ark.executor.server` / :mod:`~ark.executor.client` (the wire
protocol of ``spec/PROTOCOL.md``), :mod:`~ark.executor.simsession` and :mod:`~ark.executor.task` (the
simulated reactive layer and whole tasks, for the CLI) and :mod:`~ark.executor.demo`.
"""
