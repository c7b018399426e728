"""``make demo``: the main job.

Until the mission launcher lands this runs the smallest real thing: two of our nodes in two
processes exchanging every plume_msgs message, and prints the result.
"""

import subprocess
import sys

from plume_bringup.testing import loopback_environment


def main() -> int:
    """Run the publisher and receiver processes and print the receiver's result."""
    import os
    env = loopback_environment(int(os.environ.get('ROS_DOMAIN_ID', '42')))
    publisher = subprocess.Popen([sys.executable, '-m', 'plume_bringup.msg_roundtrip', 'publish'],
                                 env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                 start_new_session=True)
    try:
        return subprocess.call([sys.executable, '-m', 'plume_bringup.msg_roundtrip', 'receive'],
                               env=env)
    finally:
        publisher.terminate()
        publisher.wait(timeout=10)


if __name__ == '__main__':
    sys.exit(main())
