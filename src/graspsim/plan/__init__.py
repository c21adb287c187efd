"""The arm: the TIAGo in the kitchen grasps an object and carries out an action with it.

One concept per module, in the order a grasp meets them:

- :mod:`~graspsim.plan.goals`: ``T_world_grasp = T_world_object @ T_object_grasp``, the
  pre-grasp along -approach;
- :mod:`~graspsim.plan.arm`: the planning group (torso + 7 arm joints), its limits, the ready
  configuration of a world's hand (``scene.arm_world``: any hand on the wrist flange);
- :mod:`~graspsim.plan.collision`: MuJoCo's collision check of a configuration;
- :mod:`~graspsim.plan.ik`: mink IK with seeded random restarts;
- :mod:`~graspsim.plan.track`: following a schedule of hand targets by differential IK;
- :mod:`~graspsim.plan.retime`: an action's motion slowed down for the arm;
- :mod:`~graspsim.plan.rrt`: OMPL RRTConnect, simplified and densely re-checked;
- :mod:`~graspsim.plan.trajectory`: time parameterisation within the velocity limits;
- :mod:`~graspsim.plan.planner`: all of the above for one grasp and action, before physics;
- :mod:`~graspsim.plan.rollout`: the plan carried out in physics and judged;
- :mod:`~graspsim.plan.choose`: the candidates, ranked by the vote or verified by physics;
- :mod:`~graspsim.plan.execute`: candidates -> planner -> physics: ``graspsim execute``.
"""

from graspsim.plan.errors import ArmCollision, NoPath, PlanningError, Unreachable

__all__ = ["ArmCollision", "NoPath", "PlanningError", "Unreachable"]
