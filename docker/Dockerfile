# rl_nav on the official ROS 2 Jazzy image: apt ROS, colcon build, no pip ROS wheels.
# Build from the repository root:  docker build -f docker/Dockerfile -t rl_nav .
FROM ros:jazzy

ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    PIP_BREAK_SYSTEM_PACKAGES=1 \
    DEBIAN_FRONTEND=noninteractive

WORKDIR /rl_nav
COPY requirements-ros-apt.txt /rl_nav/tmp/
COPY src /rl_nav/ros_ws/src
COPY rosdep /rl_nav/rosdep

# Pinned Python packages, then system ROS packages through rosdep (our own keys for
# pymunk/torch/rosbags/gymnasium are already satisfied by pip). Pass
# --build-arg PIP_EXTRA_INDEX_URL=<CPU torch index> for the small CPU-only torch.
ARG PIP_EXTRA_INDEX_URL=
RUN apt-get update \
 && apt-get install -y --no-install-recommends python3-pip \
 && echo "yaml file:///rl_nav/rosdep/rl_nav.yaml" > /etc/ros/rosdep/sources.list.d/50-rl-nav.list \
 && pip3 install --no-cache-dir -r /rl_nav/tmp/requirements-ros-apt.txt \
 && rosdep update --rosdistro jazzy \
 && rosdep install --from-paths /rl_nav/ros_ws/src --ignore-src -y \
 && rm -rf /var/lib/apt/lists/* /rl_nav/tmp

RUN . /opt/ros/jazzy/setup.sh \
 && cd /rl_nav/ros_ws \
 && colcon build --cmake-args -DBUILD_TESTING=OFF

COPY docker/entrypoint.sh /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["bash"]
