# One learner and N actor hosts on one ROS domain (docs/MULTIHOST.md), from the image
# docker/Dockerfile builds (docker build -f docker/Dockerfile -t rl_nav .):
#
#   docker compose -f docker/compose.multihost.yaml up --scale actor=3
#
# On one machine the containers share a compose bridge network, which is one subnet:
# SUBNET discovery finds everyone on it, and nothing leaves the machine. Across machines,
# run `learner` on one and `actor` on the others with host networking and the same
# ROS_DOMAIN_ID, and either a subnet they share (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET) or
# ROS_STATIC_PEERS listing the other machines' addresses (docs/MULTIHOST.md).
# Each actor container is one actor host: actor_host runs the simulator and agent_node in
# the namespace of its hostname, with its own /clock; the learner needs no clock.
# Not built or run on our development machines (no Docker engine there); the same
# processes run across network namespaces in tests/test_multihost.py.
x-ros: &ros
  image: rl_nav
  restart: unless-stopped       # a process that dies is started again (make chaos tests it)
  networks: [rl_nav]
  environment:
    ROS_DOMAIN_ID: "${ROS_DOMAIN_ID:-42}"
    ROS_AUTOMATIC_DISCOVERY_RANGE: "${ROS_AUTOMATIC_DISCOVERY_RANGE:-SUBNET}"
    ROS_STATIC_PEERS: "${ROS_STATIC_PEERS:-}"

services:
  learner:
    <<: *ros
    hostname: learner
    command: ["ros2", "run", "rl_nav_agent", "trainer_node", "--ros-args",
              "-p", "run_dir:=/runs/multihost", "-p", "use_sim_time:=false"]
    volumes:
      - ../runs:/runs
  actor:
    <<: *ros
    deploy:
      replicas: 2               # or --scale actor=N
    command: ["ros2", "run", "rl_nav_harness", "actor_host", "--sim", "${RL_NAV_SIM:-sim_node}",
              "--logs", "/tmp/actor_logs"]
    depends_on: [learner]

networks:
  rl_nav: {}
