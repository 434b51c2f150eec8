"""Serialized (CDR) messages on the 1 kHz path: rclpy's own, or codecs generated from the .msg.

A node that receives raw bytes (``raw=True`` subscriptions: the bag gets them as they are)
decodes them with :func:`decoder`; a node that publishes bytes builds them with
:func:`encoder`. For most types that is rclpy's ``rclpy.serialization``. For the types in
:data:`GENERATED` rclpy's path was measured at least 1.5x slower than the codec that
``rosbags`` generates from the ``.msg`` definitions (``bench/controller_bench.py``
``codec`` section prints both in the same run; the message of five Contacts with six
Point/Vector3 each is the case: rclpy builds and converts one Python object per field).
There the generated codec is used, through rosbags' public typestore API
(:func:`graspil_ros.bags.typestore.typestore`: Jazzy's types and graspil_interfaces from
the installed ``.msg`` files). Both produce the same XCDR1 bytes (tested).
"""

from functools import partial

from rclpy.serialization import deserialize_message, serialize_message

from graspil_ros.bags.typestore import typestore

#: types whose rclpy (de)serialization measured >= 1.5x slower than the generated codec
GENERATED = frozenset({'graspil_interfaces/msg/ContactState',
                       'graspil_interfaces/msg/GraspTension',
                       'geometry_msgs/msg/PoseStamped'})


def type_name(cls):
    """``pkg/msg/Name`` of an rclpy message class."""
    module = cls.__module__.split('.')[0]
    return f'{module}/msg/{cls.__name__}'


def generated_types():
    """Return the generated message classes by ``pkg/msg/Name`` (:func:`encoder` input)."""
    return typestore().types


def decoder(cls, generated=None):
    """Return a function bytes -> message of rclpy class ``cls`` (or its generated twin)."""
    name = type_name(cls)
    if generated if generated is not None else name in GENERATED:
        return partial(typestore().deserialize_cdr, typename=name)
    return partial(deserialize_message, message_type=cls)


def encoder(cls, generated=None):
    """Return a function message -> bytes for ``cls`` (generated: the typestore's class)."""
    name = type_name(cls)
    if generated if generated is not None else name in GENERATED:
        serialize = typestore().serialize_cdr
        return lambda msg: bytes(serialize(msg, name))
    return serialize_message
