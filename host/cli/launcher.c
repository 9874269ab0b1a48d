// The `memtube` command: blocks the stop signals, then starts the real program (memtube_program).
//
// A program takes a signal's default action until its handlers are installed. For memtube that
// is 1-20 ms after exec (the dynamic loader maps Kokkos, HDF5 and MPI and runs their
// constructors), and even a statically linked C program spends about a millisecond of this VM's
// page faults in libc's start-up. This launcher has no libc: its entry point blocks SIGINT,
// SIGTERM and SIGUSR1 with its first system call. The blocked mask and any pending signal
// survive execve, and memtube_program unblocks them once its handlers are installed
// (install_signal_handlers), so a signal sent at any moment after exec reaches memtube's handler.
// Built with -nostdlib -ffreestanding (CMakeLists.txt); x86-64 and AArch64 Linux.
#include <signal.h>
#include <stddef.h>
#include <sys/syscall.h>

#if defined(__x86_64__)
static long system_call(long number, long a, long b, long c, long d) {
  long result;
  register long r10 __asm__("r10") = d;
  __asm__ volatile("syscall"
                   : "=a"(result)
                   : "a"(number), "D"(a), "S"(b), "d"(c), "r"(r10)
                   : "rcx", "r11", "memory");
  return result;
}
// The kernel enters at _start with the stack holding argc, argv[], NULL, envp[], NULL.
__asm__(
    ".text\n.global _start\n_start:\n xor %rbp, %rbp\n mov %rsp, %rdi\n and $-16, %rsp\n"
    " call launch\n hlt\n");
#elif defined(__aarch64__)
static long system_call(long number, long a, long b, long c, long d) {
  register long x8 __asm__("x8") = number;
  register long x0 __asm__("x0") = a;
  register long x1 __asm__("x1") = b;
  register long x2 __asm__("x2") = c;
  register long x3 __asm__("x3") = d;
  __asm__ volatile("svc 0" : "+r"(x0) : "r"(x8), "r"(x1), "r"(x2), "r"(x3) : "memory");
  return x0;
}
__asm__(".text\n.global _start\n_start:\n mov x29, #0\n mov x0, sp\n bl launch\n brk #0\n");
#else
#error "host/cli/launcher.c: add this architecture's system-call convention"
#endif

#ifndef SYS_readlink
#define MEMTUBE_READLINK_AT 1  // AArch64 has only readlinkat
#endif

static size_t length_of(const char* text) {
  size_t n = 0;
  while (text[n] != '\0') ++n;
  return n;
}

static void say(const char* text) { system_call(SYS_write, 2, (long)text, (long)length_of(text), 0); }

static void leave(int code) {
  for (;;) system_call(SYS_exit_group, code, 0, 0, 0);
}

// Where memtube_program lies relative to this launcher: beside it (build tree) or in libexec.
static const char* const program_paths[] = {"memtube_program", "../libexec/memtube/memtube_program"};

enum { kPathLimit = 4096 };

__attribute__((used)) void launch(long* stack) {
  // Bit k-1 of the kernel's signal set is signal k.
  const unsigned long stop_signals = (1UL << (SIGINT - 1)) | (1UL << (SIGTERM - 1)) | (1UL << (SIGUSR1 - 1));
  system_call(SYS_rt_sigprocmask, SIG_BLOCK, (long)&stop_signals, 0, sizeof stop_signals);

  const long argc = stack[0];
  char** argv = (char**)(stack + 1);
  char** environment = argv + argc + 1;

  char self[kPathLimit];
#ifdef MEMTUBE_READLINK_AT
  const long length =
      system_call(SYS_readlinkat, -100 /* AT_FDCWD */, (long)"/proc/self/exe", (long)self, kPathLimit - 1);
#else
  const long length = system_call(SYS_readlink, (long)"/proc/self/exe", (long)self, kPathLimit - 1, 0);
#endif
  if (length <= 0) {
    say("memtube: cannot locate the memtube executable through /proc/self/exe\n");
    leave(1);
  }
  size_t folder_length = (size_t)length;
  while (folder_length > 0 && self[folder_length - 1] != '/') --folder_length;

  for (size_t i = 0; i < sizeof program_paths / sizeof program_paths[0]; ++i) {
    char program[kPathLimit];
    const size_t tail = length_of(program_paths[i]);
    if (folder_length + tail + 1 > sizeof program) continue;
    for (size_t k = 0; k < folder_length; ++k) program[k] = self[k];
    for (size_t k = 0; k <= tail; ++k) program[folder_length + k] = program_paths[i][k];
    system_call(SYS_execve, (long)program, (long)argv, (long)environment, 0);
  }
  self[folder_length] = '\0';
  say("memtube: cannot start memtube_program: not found (or not executable) beside ");
  say(self);
  say(" or in ../libexec/memtube\n");
  leave(1);
}
