# Several transitions in one message, to amortise per-message overhead when one agent
# process serves several robots or publishes every few steps.

std_msgs/Header header       # stamp: sim time of publication
Transition[] transitions     # in the order they were produced
