# Sourced by the project's scripts: PATH and workspace locations.
# /usr/bin first: a pyenv python3 would otherwise shadow the system one that has
# catkin_pkg, rospy and rosbag.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"
DGF_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# A hidden folder: roslaunch/rospack skip dot-folders when they search the package,
# so the workspace (whose src/ links back here) does not make them loop.
DGF_WS="${DGF_WS:-${DGF_REPO}/.ws}"
export DGF_REPO DGF_WS
# Keep ROS logs inside the workspace unless the user chose otherwise.
export ROS_HOME="${ROS_HOME:-${DGF_WS}/ros_home}"
