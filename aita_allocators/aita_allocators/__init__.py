"""Task allocators for robot swarms.

``core`` holds the shared pieces (vocabulary, AITA state machine, feedback, beliefs, the
counter-based random generator), ``algorithms`` one module per allocator, ``model`` Cornejo's
abstract model. Nothing here imports ROS; the ROS node adapter lives in ``ros``.
"""
