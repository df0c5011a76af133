"""The mobile pick-and-place benchmark of Iovino, Styrud, Falco and Smith (ICRA 2021) as a task.

``world`` is the high-level state machine (robot, head, arm, cubes, localisation estimate),
``cost`` its cost function, ``leaves`` the behaviours and conditions bound to it, ``task``
the :class:`~bt_search.tasks.pickplace.task.PickPlaceTask` and its ``task_params``.
"""
