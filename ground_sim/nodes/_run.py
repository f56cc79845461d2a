"""
The ``main`` of a one-node executable: init rclpy, build the node, spin it, always clean up.

Used by the simulator, FBW and scripted pilot nodes. The recorder (its own SIGINT flag,
so that no ``KeyboardInterrupt`` lands inside a chunk write), the replay and the joystick
node have start-up and shutdown steps of their own and keep their own ``main``.
"""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger


def run_node(make_node, make_executor, spin, args=None, startup_errors=(), logger_name='',
             interrupted=0):
    """
    Run one node until ``spin`` returns; the node is always destroyed and rclpy shut down.

    ``KeyboardInterrupt`` (SIGINT) and ``ExternalShutdownException`` end the run quietly
    with the exit code ``interrupted``; any other exception propagates after the clean-up.

    Parameters
    ----------
    make_node : callable
        ``make_node() -> rclpy.node.Node``, called after ``rclpy.init``.
    make_executor : callable
        ``make_executor(node) -> rclpy.executors.Executor``; the node is added to it.
    spin : callable
        ``spin(node, executor) -> int``: spins until done and returns the exit code.
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (ROS arguments included).
    startup_errors : type or tuple of type
        Exceptions logged as fatal ``cannot start: ...`` on ``logger_name``, exit code 1.
    logger_name : str
        Logger of the start-up error message.
    interrupted : int
        Exit code after SIGINT or an external shutdown.

    Returns
    -------
    int
        The exit code.

    """
    rclpy.init(args=args)
    node = None
    code = interrupted
    try:
        node = make_node()
        executor = make_executor(node)
        executor.add_node(node)
        code = spin(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except startup_errors as exc:
        get_logger(logger_name).fatal(f'cannot start: {exc}')
        code = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
