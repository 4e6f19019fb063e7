/* exohaptics image: additions to GNU ld's default script for a static x86-64 Linux ELF.
 *
 * This script is INSERTed into the default one (the C runtime's own sections stay where the
 * toolchain expects them) and adds:
 *   .exo_tasks  the constexpr task table of the cyclic executive (read-only, kept);
 *   .exo_state  all static control state: the application object with every driver, law,
 *               buffer and statistic (NOLOAD: zero-filled at load, no bytes in the file);
 * and asserts that static RAM (.data + .bss + .tdata + .tbss + .exo_state) fits the budget that
 * the Makefile passes per board as EXO_RAM_BUDGET (--defsym).
 */
SECTIONS
{
  .exo_tasks : ALIGN(64)
  {
    PROVIDE_HIDDEN(__exo_tasks_start = .);
    KEEP(*(.exo_tasks))
    PROVIDE_HIDDEN(__exo_tasks_end = .);
  }
}
INSERT AFTER .rodata;

SECTIONS
{
  .exo_state (NOLOAD) : ALIGN(64)
  {
    PROVIDE_HIDDEN(__exo_state_start = .);
    *(.exo_state)
    *(.exo_state.*)
    PROVIDE_HIDDEN(__exo_state_end = .);
  }
}
INSERT AFTER .bss;

ASSERT(SIZEOF(.exo_tasks) > 0, "exohaptics: the task table (.exo_tasks) is missing");
ASSERT(SIZEOF(.data) + SIZEOF(.bss) + SIZEOF(.tdata) + SIZEOF(.tbss) + SIZEOF(.exo_state) <= EXO_RAM_BUDGET,
       "exohaptics: static RAM over budget (see the size report and EXO_RAM_BUDGET in boards/<board>/board.mk)");
