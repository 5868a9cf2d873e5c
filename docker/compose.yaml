# sim, trainer and agent as three containers (and viz_node with --profile viz) on one DDS domain (the actor/learner split),
# from the image docker/Dockerfile builds:
#   docker build -f docker/Dockerfile -t rl_nav .
#   docker compose -f docker/compose.yaml up            # RL_NAV_SIM=kinematic_sim for the other
# The containers share the host's network, so DDS discovery works as between processes,
# and by default stays on this host (LOCALHOST). To split across machines, run the trainer
# service on one and sim + agent on another, both with the same ROS_DOMAIN_ID and
# ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET:
#   ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET docker compose -f docker/compose.yaml up trainer
#   ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET docker compose -f docker/compose.yaml up sim agent
# Not built or run on our development machines (no Docker engine there).
x-ros: &ros
  image: rl_nav
  restart: unless-stopped       # a process that dies is started again (make chaos tests it)
  network_mode: host
  ipc: host                     # lets DDS use shared memory between the containers
  environment:
    ROS_DOMAIN_ID: "${ROS_DOMAIN_ID:-42}"
    ROS_AUTOMATIC_DISCOVERY_RANGE: "${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

services:
  sim:
    <<: *ros
    command: ["ros2", "run", "rl_nav_sim", "${RL_NAV_SIM:-sim_node}"]
  trainer:
    <<: *ros
    command: ["ros2", "run", "rl_nav_agent", "trainer_node", "--ros-args",
              "-p", "run_dir:=/runs/compose", "-p", "use_sim_time:=true"]
    volumes:
      - ../runs:/runs
  agent:
    <<: *ros
    command: ["ros2", "run", "rl_nav_agent", "agent_node", "--ros-args",
              "-p", "use_sim_time:=true"]
    depends_on: [sim, trainer]
  viz:                          # live view: Foxglove app -> ws://localhost:8765
    <<: *ros
    command: ["ros2", "run", "rl_nav_tools", "viz_node"]
    profiles: [viz]             # docker compose --profile viz up
