/* Arm MPS2 AN385/AN386/AN500 images (QEMU's mps2-an385, mps2-an386, mps2-an500): ZBT SSRAM1,
   4 MiB at 0x0, holds the code (QEMU loads the ELF there); ZBT SSRAM2&3, 4 MiB at
   0x20000000, the data and stack (`info mtree` in QEMU 7.2 shows both). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
