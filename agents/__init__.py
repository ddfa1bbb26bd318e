"""Seat controllers, training and evaluation (built in a later issue).

Controllers will share one interface, the stable-baselines3 ``predict`` call,
so that evaluation treats trained policies and classic controllers alike.
"""
