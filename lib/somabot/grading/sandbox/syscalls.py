"""The system calls the sandbox refuses: a seccomp filter for bubblewrap's ``--seccomp``.

The sandbox's limits are per process (``RLIMIT_AS``, ``RLIMIT_FSIZE``), and the kernel
counts some memory against neither: System V shared memory lives on after ``shmdt``
until its IPC namespace ends, and a ``memfd_create`` file is as large as its size limit
times the open files. Both are refused, with every call that changes mounts or
namespaces, reaches other processes' memory, or opens kernel interfaces no answer needs
(see ``seccomp(2)``, ``unshare(2)``, ``shmget(2)``, ``memfd_create(2)``). The sandbox
has no capability anyway; the filter makes what would only fail for lack of one, or
would cost host memory, fail first.

:func:`program` is the classic BPF program, as bytes of ``struct sock_filter``, for
this machine's architecture (x86_64, aarch64); a call of another architecture's ABI
(32-bit or x32 calls on x86_64) ends the process. Numbers from the kernel's
``arch/x86/entry/syscalls/syscall_64.tbl`` and ``include/uapi/asm-generic/unistd.h``.
"""

from __future__ import annotations

import errno
import platform
import struct

#: Refused with EPERM, by name (the same on every architecture).
REFUSED = (
    # memory the process limits do not count
    "shmget", "shmat", "shmctl", "shmdt", "msgget", "mq_open", "memfd_create",
    "memfd_secret",
    # mounts and namespaces (clone with a namespace flag is refused apart)
    "mount", "umount2", "pivot_root", "chroot", "unshare", "setns", "open_tree",
    "move_mount", "fsopen", "fsconfig", "fsmount", "fspick", "mount_setattr",
    # other processes, kernel interfaces
    "ptrace", "process_vm_readv", "process_vm_writev", "keyctl", "add_key", "request_key",
    "bpf", "perf_event_open", "userfaultfd", "io_uring_setup", "io_uring_enter",
    "io_uring_register", "name_to_handle_at", "open_by_handle_at",
    # the machine's own state
    "kexec_load", "init_module", "finit_module", "delete_module", "acct", "swapon",
    "swapoff", "reboot", "sethostname", "setdomainname",
)

_X86_64 = {
    "shmget": 29, "shmat": 30, "shmctl": 31, "clone": 56, "shmdt": 67, "msgget": 68,
    "ptrace": 101, "pivot_root": 155, "chroot": 161, "acct": 163, "mount": 165,
    "umount2": 166, "swapon": 167, "swapoff": 168, "reboot": 169, "sethostname": 170,
    "setdomainname": 171, "init_module": 175, "delete_module": 176, "mq_open": 240,
    "kexec_load": 246, "add_key": 248, "request_key": 249, "keyctl": 250, "unshare": 272,
    "perf_event_open": 298, "name_to_handle_at": 303, "open_by_handle_at": 304,
    "setns": 308, "process_vm_readv": 310, "process_vm_writev": 311, "finit_module": 313,
    "memfd_create": 319, "bpf": 321, "userfaultfd": 323, "io_uring_setup": 425,
    "io_uring_enter": 426, "io_uring_register": 427, "open_tree": 428, "move_mount": 429,
    "fsopen": 430, "fsconfig": 431, "fsmount": 432, "fspick": 433, "clone3": 435,
    "mount_setattr": 442, "memfd_secret": 447,
}
_AARCH64 = {
    "umount2": 39, "mount": 40, "pivot_root": 41, "chroot": 51, "acct": 89, "unshare": 97,
    "kexec_load": 104, "init_module": 105, "delete_module": 106, "ptrace": 117,
    "reboot": 142, "sethostname": 161, "setdomainname": 162, "mq_open": 180, "msgget": 186,
    "shmget": 194, "shmctl": 195, "shmat": 196, "shmdt": 197, "add_key": 217,
    "request_key": 218, "keyctl": 219, "clone": 220, "swapon": 224, "swapoff": 225,
    "perf_event_open": 241, "name_to_handle_at": 264, "open_by_handle_at": 265,
    "setns": 268, "process_vm_readv": 270, "process_vm_writev": 271, "finit_module": 273,
    "memfd_create": 279, "bpf": 280, "userfaultfd": 282, "io_uring_setup": 425,
    "io_uring_enter": 426, "io_uring_register": 427, "open_tree": 428, "move_mount": 429,
    "fsopen": 430, "fsconfig": 431, "fsmount": 432, "fspick": 433, "clone3": 435,
    "mount_setattr": 442, "memfd_secret": 447,
}
#: machine -> (AUDIT_ARCH_*, numbers, first number of another ABI sharing the arch)
ARCHES = {"x86_64": (0xC000003E, _X86_64, 0x40000000), "aarch64": (0xC00000B7, _AARCH64, None)}

#: clone(2) flags that make a namespace (CLONE_NEWNS, NEWCGROUP, NEWUTS, NEWIPC, NEWUSER,
#: NEWPID, NEWNET); clone3(2), whose flags a filter cannot read, answers ENOSYS, and the
#: C library falls back to clone.
NAMESPACE_FLAGS = 0x00020000 | 0x02000000 | 0x04000000 | 0x08000000 | 0x10000000 \
    | 0x20000000 | 0x40000000

_LD_W_ABS, _JEQ, _JGE, _JSET, _RET = 0x20, 0x15, 0x35, 0x45, 0x06
_ALLOW, _ERRNO, _KILL_PROCESS = 0x7FFF0000, 0x00050000, 0x80000000
_NR, _ARCH, _ARG0 = 0, 4, 16  # offsets in struct seccomp_data (little-endian low word)


class UnknownArchitecture(ValueError):
    """No system call numbers are known for this machine."""


def program(machine: str | None = None) -> bytes:
    """The filter for ``machine`` (``platform.machine()`` by default)."""
    machine = machine or platform.machine()
    if machine not in ARCHES:
        raise UnknownArchitecture(
            f"the sandbox's system call filter knows x86_64 and aarch64, not {machine}")
    arch, numbers, other_abi = ARCHES[machine]
    code: list[tuple[int, object, object, int]] = [
        (_LD_W_ABS, 0, 0, _ARCH),
        (_JEQ, 1, 0, arch),
        (_RET, 0, 0, _KILL_PROCESS),
        (_LD_W_ABS, 0, 0, _NR),
    ]
    if other_abi is not None:
        code.append((_JGE, "enosys", 0, other_abi))
    code += [(_JEQ, "eperm", 0, numbers[name]) for name in REFUSED]
    code += [(_JEQ, "enosys", 0, numbers["clone3"]),
             (_JEQ, 0, "allow", numbers["clone"]),
             (_LD_W_ABS, 0, 0, _ARG0),
             (_JSET, "eperm", "allow", NAMESPACE_FLAGS)]
    labels = {"allow": len(code), "eperm": len(code) + 1, "enosys": len(code) + 2}
    code += [(_RET, 0, 0, _ALLOW), (_RET, 0, 0, _ERRNO | errno.EPERM),
             (_RET, 0, 0, _ERRNO | errno.ENOSYS)]
    out = bytearray()
    for k, (op, jt, jf, value) in enumerate(code):
        jt = labels[jt] - k - 1 if isinstance(jt, str) else jt
        jf = labels[jf] - k - 1 if isinstance(jf, str) else jf
        out += struct.pack("=HBBI", op, jt, jf, value)
    return bytes(out)
