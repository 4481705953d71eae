"""The federate's option values the command line offers before anything heavy is imported."""

CORE_TYPES = ("zmq", "tcp", "ipc")
"""HELICS core types a federate may use (each reaches a broker of the same type)"""

INIT_ITERATIONS = 10
"""initial-value iterations at time 0; a chain of N federates settles in N"""
