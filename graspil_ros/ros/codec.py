"""Serialized (CDR) messages on the 1 kHz path: rclpy's own, or codecs generated from the .msg.

A node that receives raw bytes (``raw=True`` subscriptions: the bag gets them as they are)
decodes them with :func:`decoder` (on the 1 kHz loop with a :mod:`graspil_ros.bags.cdr`
reader of the fields it takes first); a node that publishes bytes builds them with
:func:`encoder` (or, where the layout never changes, a
:class:`graspil_ros.bags.cdr.Template`). For most types that is rclpy's
``rclpy.serialization``. For the types in :data:`GENERATED` rclpy's path was measured at
least 1.5x slower than the codec that ``rosbags`` generates from the ``.msg`` definitions
(``bench/controller_bench.py`` ``codec`` section prints both in the same run; the message
of five Contacts with six Point/Vector3 each is the case: rclpy builds and converts one
Python object per field).
There the generated codec is used, through rosbags' public typestore API
(:func:`graspil_ros.bags.typestore.typestore`: Jazzy's types and graspil_interfaces from
the installed ``.msg`` files). Both produce the same XCDR1 bytes (tested).
"""

from functools import partial

from rclpy.serialization import deserialize_message, serialize_message

from graspil_ros.bags import cdr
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


def decoder(cls, generated=None, reader=None):
    """Return a function bytes -> message of rclpy class ``cls`` (or its generated twin).

    ``reader``: a :mod:`graspil_ros.bags.cdr` reader of the fields the caller takes, tried
    first; bytes it declines (:class:`~graspil_ros.bags.cdr.FieldError`) are deserialized
    whole, as without it.
    """
    name = type_name(cls)
    if generated if generated is not None else name in GENERATED:
        whole = partial(typestore().deserialize_cdr, typename=name)
    else:
        whole = partial(deserialize_message, message_type=cls)
    if reader is None:
        return whole

    def decode(data):
        try:
            return reader(data)
        except cdr.FieldError:
            return whole(data)
    return decode


def encoder(cls, generated=None):
    """Return a function message -> bytes for ``cls`` (generated: the typestore's class)."""
    name = type_name(cls)
    if generated if generated is not None else name in GENERATED:
        serialize = typestore().serialize_cdr
        return lambda msg: bytes(serialize(msg, name))
    return serialize_message
