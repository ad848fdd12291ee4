/* A stand-in for Windows' bcryptprimitives.dll, for the Wine test only (wine_check.py puts it
 * beside the test host, never into an FMU). Rust's standard library takes its random seeds
 * from ProcessPrng in bcryptprimitives.dll, which Windows 10 and later have and Debian's
 * Wine 8 lacks; this gives the same bytes' worth of randomness through RtlGenRandom
 * (advapi32's SystemFunction036). Nothing in roadtrain's results depends on the seeds. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG part = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, part)) {
            return FALSE;
        }
        data += part;
        length -= part;
    }
    return TRUE;
}
