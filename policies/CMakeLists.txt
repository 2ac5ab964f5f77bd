# policies: grasp, suction and push planners and the search policies (issues 3 and 4).
# Nothing is built here yet; see policies/README.md.
