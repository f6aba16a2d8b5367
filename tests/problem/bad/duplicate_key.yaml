name: twice
robot: bmm17
name: again
tasks: []
